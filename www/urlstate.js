// The configuration in the URL hash. Decoding and encoding happen in Rust (src/urlstate.rs):
// the hash is checked against an allow-list generated from the defaults, and the configuration
// is built by serde, so no path from a link is ever walked in JavaScript (a hash such as
// `#target.explicit.__proto__.attrs=…` cannot reach Object.prototype).

/**
 * Decodes a hash (without '#') into {config, presetId}; throws the module's error (field "link"
 * for a link longer than urlstate::MAX_HASH_LENGTH) whose message says what is wrong.
 */
export function linkFromHash(api, hash) {
  const { config, presetId, embed } = api.decodeHash(hash);
  return { config, presetId: presetId ?? null, embed: embed ?? null };
}

/** The hash (without '#') for a configuration: the active preset alone, or its differences from the defaults. */
export function hashForConfig(api, config, presetId) {
  return api.encodeHash(config, presetId ?? undefined);
}
