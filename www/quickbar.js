// The phone's quick bar (#quickbar, shown at 600 px wide or less, sticky above the results):
// the preset, M and the noise factor, mirrored from the controls, which stay the one source.
// The bar's controls write into the real ones and dispatch the events typing there would;
// the bar re-reads the real ones after every input and every render.

const byId = (id) => document.getElementById(id);

/** [bar control id, real control id, real error id] of the mirrored number inputs. */
const MIRRORS = [
  ['quick-order', 'pf-order', 'pf-order-error'],
  ['quick-noise', 'noise-scale', 'noise-scale-error'],
];

/** Rebuilds the preset options from the preset buttons (label and id), if they changed. */
function syncPresetOptions(select) {
  const buttons = [...document.querySelectorAll('#presets button[data-preset]')];
  const want = ['', ...buttons.map((b) => b.dataset.preset)];
  const have = [...select.options].map((o) => o.value);
  if (want.join('|') === have.join('|')) return;
  const custom = document.createElement('option');
  custom.value = '';
  custom.textContent = 'modified';
  const options = buttons.map((b) => {
    const o = document.createElement('option');
    o.value = b.dataset.preset;
    o.textContent = b.textContent;
    return o;
  });
  select.replaceChildren(custom, ...options);
}

/** Copies the real controls' values, validity and errors into the bar. */
export function syncQuickbar() {
  const select = byId('quick-preset');
  if (!select) return;
  syncPresetOptions(select);
  const pressed = document.querySelector('#presets button[aria-pressed="true"]');
  const preset = pressed?.dataset.preset ?? '';
  if (select.value !== preset) select.value = preset;
  select.options[0].hidden = preset !== '';
  const errors = [];
  for (const [barId, realId, errorId] of MIRRORS) {
    const bar = byId(barId);
    const real = byId(realId);
    if (!bar || !real) continue;
    // What the bar itself last sent stays as typed (a number input reads a partial "1e" as "").
    if (real.value !== bar.dataset.sent && bar.value !== real.value) {
      bar.value = real.value;
      delete bar.dataset.sent;
    }
    const invalid = real.getAttribute('aria-invalid') === 'true';
    bar.setAttribute('aria-invalid', String(invalid));
    const text = byId(errorId)?.textContent.trim();
    if (invalid && text) errors.push(text);
  }
  const error = byId('quick-error');
  const text = errors.join(' ');
  if (error.textContent !== text) error.textContent = text;
}

/** Writes `value` into the real control `id` and dispatches `type`, as typing there would. */
function forward(id, value, type) {
  const real = byId(id);
  if (!real) return;
  real.value = value;
  real.dispatchEvent(new Event(type, { bubbles: true }));
}

/** Wires the bar: its edits go to the real controls; it follows them. */
export function attachQuickbar() {
  const select = byId('quick-preset');
  if (!select) return;
  select.addEventListener('change', () => {
    document.querySelector(`#presets button[data-preset="${CSS.escape(select.value)}"]`)?.click();
  });
  for (const [barId, realId] of MIRRORS) {
    const bar = byId(barId);
    bar.addEventListener('input', () => {
      bar.dataset.sent = bar.value;
      forward(realId, bar.value, 'input');
    });
    // The input events already carried the value; on commit the bar shows the control's value again.
    bar.addEventListener('change', () => syncQuickbar());
  }
  const resync = () => syncQuickbar();
  byId('controls')?.addEventListener('input', resync);
  byId('controls')?.addEventListener('change', resync);
  const watch = new MutationObserver(resync);
  for (const id of ['timing', 'status', 'presets', 'pf-order-error', 'noise-scale-error']) {
    const e = byId(id);
    if (e) watch.observe(e, { childList: true, subtree: true, characterData: true, attributes: true, attributeFilter: ['aria-pressed'] });
  }
  for (const [, realId] of MIRRORS) {
    const e = byId(realId);
    if (e) watch.observe(e, { attributes: true, attributeFilter: ['aria-invalid'] });
  }
  syncQuickbar();
}
