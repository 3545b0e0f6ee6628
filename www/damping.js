// Poles typed as a continuous mode: a damping ratio ζ and a natural frequency ωn (or a settling
// time), mapped to the z-plane by z = exp(sT) with T the sampling period of the setting on
// screen. The module computes the pair and checks the values (dampedPair, src/design.rs); this
// file reads the fields, shows the mapping and puts the pair in place of the selected desired
// pole and its partner (its conjugate, or for a real pole the nearest other real pole).

import { fmt } from './format.js';
import { byId, fieldError } from './ui.js';
import { schema } from './schema.js';
import { partnerOf, splitPartnerOf } from './interact.js';

/** The fields: input id, the module's field, the on-screen label. */
export const DAMPING_FIELDS = [
  { id: 'damping-zeta', field: 'damping.zeta', label: 'Damping ratio ζ' },
  { id: 'damping-wn', field: 'damping.wn', label: 'Natural frequency ωn' },
  { id: 'damping-ts', field: 'damping.settling', label: 'Settling time' },
];

/** "0.8913±0.1535i" (a pair) or "0.7408, 0.5488" (two real values). */
function pairText([a, b], unit = '') {
  if (a[1] !== 0) return `${fmt(a[0])} ± ${fmt(Math.abs(a[1]))}j${unit}`;
  return `${fmt(a[0])}${unit}, ${fmt(b[0])}${unit}`;
}

/**
 * Reads the fields: {zeta, wn, settling} (wn or settling undefined when empty; ωn wins when both
 * are given) or {error: {id, message}} naming the field's label and the text that is not a number.
 */
export function readDamping(values) {
  const out = {};
  for (const f of DAMPING_FIELDS) {
    const t = String(values[f.id] ?? '').trim();
    if (t === '') {
      if (f.id === 'damping-zeta') return { error: { id: f.id, message: `${f.label} is missing: type a number above 0 and at most ${schema().damping.zetaMax}` } };
      continue;
    }
    const v = Number(t);
    if (!Number.isFinite(v)) return { error: { id: f.id, message: `${f.label} must be a number (got "${t.slice(0, 40)}")` } };
    out[f.id] = v;
  }
  if (out['damping-wn'] === undefined && out['damping-ts'] === undefined) return { error: { id: 'damping-wn', message: 'Natural frequency ωn is missing: give ωn (rad/s) or the settling time (s)' } };
  return { zeta: out['damping-zeta'], wn: out['damping-wn'], settling: out['damping-wn'] === undefined ? out['damping-ts'] : undefined };
}

/**
 * `poles` with the selected pole `i` and its partner replaced by the pair `z` ([[re, im], [re,
 * im]]); the partner is the conjugate of a complex pole, else the nearest other real pole.
 * Null when the list has fewer than two poles.
 */
export function placePair(poles, i, z) {
  if (poles.length < 2) return null;
  const k = i >= 0 && i < poles.length ? i : 0;
  let j = partnerOf(poles, k);
  if (j < 0) j = splitPartnerOf(poles, k);
  if (j < 0) j = poles.findIndex((_, n) => n !== k);
  const out = poles.map((p) => [...p]);
  out[k] = [...z[0]];
  out[j] = [...z[1]];
  return out;
}

/**
 * Wires the fields. `host`: {api() (the module's exports), period() (T, s), poles(s),
 * selected(s), apply(s, poles), editable(), guarded(fn)}.
 */
export function attachDamping(host) {
  const status = byId('damping-map');
  /** The pair for the fields, or null (the error is shown at its field). */
  const compute = () => {
    for (const f of DAMPING_FIELDS) fieldError(f.id, null);
    const read = readDamping(Object.fromEntries(DAMPING_FIELDS.map((f) => [f.id, byId(f.id).value])));
    if (read.error) {
      fieldError(read.error.id, read.error.message);
      status.textContent = '';
      return null;
    }
    const T = host.period();
    try {
      // [s1, s2, z1, z2] as re, im pairs, then ωn
      const v = host.api().dampedPair(read.zeta, read.wn, read.settling, T);
      const p = { s: [[v[0], v[1]], [v[2], v[3]]], z: [[v[4], v[5]], [v[6], v[7]]], wn: v[8] };
      status.textContent = `s = ${pairText(p.s)} rad/s (ωn = ${fmt(p.wn)} rad/s) → z = exp(sT) = ${pairText(p.z)}, with T = ${fmt(T)} s`;
      return p;
    } catch (e) {
      const f = DAMPING_FIELDS.find((x) => x.field === e?.field) ?? DAMPING_FIELDS[1];
      fieldError(f.id, String(e?.message ?? e).replace(e?.field ?? '', f.label));
      status.textContent = '';
      return null;
    }
  };
  for (const f of DAMPING_FIELDS) byId(f.id).addEventListener('input', host.guarded(compute));
  byId('damping-set').addEventListener('click', host.guarded(() => {
    const p = compute();
    if (!p) return;
    const s = Number(byId('damping-sub').value) === 1 ? 1 : 0;
    if (!host.editable()) {
      status.textContent = 'The desired poles are eig(Ad) of the explicit target: choose a canonical or nominal target to place them.';
      return;
    }
    const out = placePair(host.poles(s), host.selected(s), p.z);
    if (out) host.apply(s, out);
  }));
  return { compute };
}
