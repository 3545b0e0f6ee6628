// Embed mode: `#…&embed=polemap,metrics[,controls]` shows only the chosen panels in a compact
// layout for an iframe in a course page, and the snippet tool writes that iframe for the current
// setting. The list is checked in Rust (src/urlstate.rs) before it reaches this file.

import { schema } from './schema.js';

/**
 * The embeddable panels, in the module's order (schema().panels, the list src/urlstate.rs checks
 * a link against), each with its card: the element of index.html whose `data-panel` is the name,
 * and its `data-panel-label`. `controls` is the form, not a card, and is left out.
 */
export function panelCards() {
  return schema().panels.filter((name) => name !== 'controls').map((name) => {
    const card = document.querySelector(`[data-panel="${name}"]`);
    if (!card) throw new Error(`internal error (please report): the page has no card for the panel ${name}`);
    return { name, card, label: card.dataset.panelLabel ?? name };
  });
}

/** Shows only `panels` (an array of names; null leaves embed mode). */
export function applyEmbed(panels) {
  const on = Array.isArray(panels) && panels.length > 0;
  document.body.classList.toggle('embed', on);
  document.body.classList.toggle('embed-controls', on && panels.includes('controls'));
  for (const { name, card } of panelCards()) {
    if (on && !panels.includes(name)) card.setAttribute('data-embed-hidden', '');
    else card.removeAttribute('data-embed-hidden');
  }
  const open = document.getElementById('embed-open');
  if (open) {
    const full = `${location.pathname}${location.search}#${location.hash.replace(/^#/, '').split('&').filter((kv) => !kv.startsWith('embed=')).join('&')}`;
    open.href = full;
  }
}

/** The iframe HTML for the page at `pageUrl` with `hash` (no '#'), showing `panels`. */
export function snippet(pageUrl, hash, panels, height) {
  const embed = `embed=${panels.join(',')}`;
  const src = `${pageUrl}#${hash ? `${hash}&` : ''}${embed}`;
  const h = Math.max(200, Math.min(3000, Math.round(Number(height) || 700)));
  const attr = (s) => s.replace(/&/g, '&amp;').replace(/"/g, '&quot;').replace(/</g, '&lt;');
  // The script (optional) sizes the iframe to its content (www/embed-parent.js); without it the height stays.
  const sizer = new URL('embed-parent.js', pageUrl).href;
  return `<iframe src="${attr(src)}" title="Data-driven pole placement lab" width="100%" height="${h}" style="border:0" loading="lazy" data-ddpp-autosize></iframe>\n<script src="${attr(sizer)}" defer></script>`;
}

/** Builds the snippet tool inside `box`: panel checkboxes, a height, the iframe text and a copy button. */
export function buildSnippetTool(box, currentHash) {
  const list = document.createElement('div');
  list.className = 'embed-list';
  const defaults = new Set(['polemap', 'metrics']);
  const labels = new Map(panelCards().map((p) => [p.name, p.label]));
  for (const name of schema().panels) {
    const id = `embed-${name}`;
    const wrap = document.createElement('div');
    wrap.className = 'field check';
    const input = document.createElement('input');
    Object.assign(input, { type: 'checkbox', id, value: name, checked: defaults.has(name) });
    const label = document.createElement('label');
    label.htmlFor = id;
    label.textContent = name === 'controls' ? 'the controls' : labels.get(name);
    wrap.append(input, label);
    list.append(wrap);
  }
  const heightField = document.createElement('div');
  heightField.className = 'field';
  const hl = document.createElement('label');
  hl.htmlFor = 'embed-height';
  hl.textContent = 'Height (px)';
  const hi = document.createElement('input');
  Object.assign(hi, { id: 'embed-height', type: 'number', min: '200', max: '3000', step: '50', value: '700' });
  heightField.append(hl, hi);
  const outLabel = document.createElement('label');
  outLabel.htmlFor = 'embed-snippet';
  outLabel.textContent = 'Paste this into the course page';
  const out = document.createElement('textarea');
  Object.assign(out, { id: 'embed-snippet', rows: 4, readOnly: true, spellcheck: false });
  const copy = document.createElement('button');
  copy.type = 'button';
  copy.id = 'embed-copy';
  copy.textContent = 'Copy the embed snippet';
  const said = document.createElement('span');
  said.className = 'hint';
  said.setAttribute('aria-live', 'polite');
  const refresh = () => {
    const panels = [...list.querySelectorAll('input:checked')].map((i) => i.value);
    const page = `${location.origin}${location.pathname}`;
    out.value = panels.some((p) => p !== 'controls') ? snippet(page, currentHash(), panels, hi.value) : 'Choose at least one result panel.';
  };
  list.addEventListener('change', refresh);
  hi.addEventListener('input', refresh);
  copy.addEventListener('click', async () => {
    refresh();
    try {
      await navigator.clipboard.writeText(out.value);
      said.textContent = 'Copied.';
    } catch {
      out.focus();
      out.select();
      said.textContent = 'Select and copy the text above (the browser did not allow copying here).';
    }
  });
  box.append(list, heightField, outLabel, out, copy, said);
  return { refresh };
}
