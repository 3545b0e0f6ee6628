// The controls: which configuration field each one edits, filling them from a configuration,
// reading them back (with the local parsing the Rust side cannot do, such as "is this a
// number"), and showing field errors.

import { states } from './figures.js';
import { getPath, setPath, clone } from './paths.js';
import { poleText, vectorText, matrixText, fmt } from './format.js';
import { isTrap } from './engine.js';
import { inWords } from './fieldwords.js';

const U32_MAX = 4294967295;
import { byId } from './ui.js';

const isExplicit = () => byId('target-kind').value === 'explicit';

/** Every control that edits the configuration: element id, field path, kind and its parameters (built once the module's schema is there: a σ per state). */
export function fields() {
  fieldList ??= Object.freeze([...buildFields(), ...extraFields]);
  return fieldList;
}

let fieldList = null;
/** Controls built at start from the module (the robot's parameters: robotparams.js). */
const extraFields = [];

/** Adds controls built from the module at start ({id, path, kind}); a path already there is skipped. */
export function addFields(list) {
  for (const f of list) if (!extraFields.some((x) => x.path === f.path)) extraFields.push(Object.freeze({ ...f }));
  fieldList = null;
}

function buildFields() {
  return [
  { id: 'poles-sub1', path: 'desiredPoles.sub1', kind: 'poles', n: 4, when: () => !isExplicit() },
  { id: 'poles-sub2', path: 'desiredPoles.sub2', kind: 'poles', n: 2, when: () => !isExplicit() },
  { id: 'method', path: 'solver.method', kind: 'select' },
  { id: 'pf-enabled', path: 'solver.prefilter.enabled', kind: 'checkbox' },
  // 1 ≤ M ≤ the window length is the module's rule (validateConfig names it); here only what a count can hold.
  { id: 'pf-order', path: 'solver.prefilter.order', kind: 'int', min: 0 },
  { id: 'target-kind', path: 'target.kind', kind: 'select' },
  { id: 'ad-sub1', path: 'target.explicit.sub1.ad', kind: 'matrix', when: isExplicit },
  { id: 'bd-sub1', path: 'target.explicit.sub1.bd', kind: 'matrix', when: isExplicit },
  { id: 'ad-sub2', path: 'target.explicit.sub2.ad', kind: 'matrix', when: isExplicit },
  { id: 'bd-sub2', path: 'target.explicit.sub2.bd', kind: 'matrix', when: isExplicit },
  ...states().map((s, i) => ({ id: `sigma-${i}`, path: `experiment.noiseStd[${i}]`, kind: 'number' })),
  { id: 'noise-scale', path: 'experiment.noiseScale', kind: 'number' },
  { id: 'exc-kind', path: 'experiment.excitation.kind', kind: 'select' },
  { id: 'amp-0', path: 'experiment.excitation.amplitude[0]', kind: 'number' },
  { id: 'amp-1', path: 'experiment.excitation.amplitude[1]', kind: 'number' },
  { id: 'chirp-start', path: 'experiment.excitation.chirpStart', kind: 'number', when: () => byId('exc-kind').value === 'chirp' },
  { id: 'chirp-end', path: 'experiment.excitation.chirpEnd', kind: 'number', when: () => byId('exc-kind').value === 'chirp' },
  { id: 'seed-excitation', path: 'experiment.seeds.excitation', kind: 'int', min: 0, max: U32_MAX },
  { id: 'seed-noise', path: 'experiment.seeds.noise', kind: 'int', min: 0, max: U32_MAX },
  { id: 'window-start', path: 'experiment.window.start', kind: 'int', min: 0 },
  { id: 'window-length', path: 'experiment.window.length', kind: 'int', min: 1 },
  { id: 'samples', path: 'experiment.samples', kind: 'int', min: 1 },
  { id: 'gain-sub1', path: 'initialGain.sub1', kind: 'vector', n: 4 },
  { id: 'gain-sub2', path: 'initialGain.sub2', kind: 'vector', n: 2 },
  { id: 'inertia', path: 'nominalInertiaDivisor', kind: 'number' },
  { id: 'feedback', path: 'experiment.feedback', kind: 'select' },
  { id: 'integrator', path: 'experiment.integrator', kind: 'select' },
  { id: 'meas-kind', path: 'experiment.measurement.kind', kind: 'select' },
  { id: 'meas-counts', path: 'experiment.measurement.countsPerRevolution', kind: 'int', min: 16, max: 16777216, when: () => byId('meas-kind').value === 'rig' },
  { id: 'sat-enabled', path: 'experiment.saturation.enabled', kind: 'checkbox' },
  { id: 'sat-limit', path: 'experiment.saturation.limit', kind: 'number' },
  ];
}

/** Range sliders that mirror a number input: slider id → {target, toSlider, fromSlider}. */
const SLIDERS = {
  'pf-order-slider': { target: 'pf-order', toSlider: (v) => v, fromSlider: (s) => String(Math.round(s)) },
  'noise-scale-slider': {
    target: 'noise-scale',
    toSlider: (v) => (v > 0 ? Math.log10(v) : -Infinity),
    fromSlider: (s) => String(Number((10 ** s).toPrecision(3))),
  },
};

/** Creates the six σ inputs (one per measured state) with their σ² read-outs (DOM calls, no markup). */
export function buildNoiseGrid() {
  const grid = byId('noise-grid');
  grid.replaceChildren(...states().map((s, i) => {
    const wrap = document.createElement('div');
    wrap.className = 'field';
    const label = document.createElement('label');
    label.htmlFor = `sigma-${i}`;
    label.textContent = `σ ${s.name} (${s.unit})`;
    const input = document.createElement('input');
    Object.assign(input, { id: `sigma-${i}`, type: 'number', min: '0', step: 'any' });
    input.setAttribute('aria-describedby', `sigma-${i}-var sigma-${i}-error noise-hint`);
    const out = document.createElement('output');
    Object.assign(out, { id: `sigma-${i}-var`, className: 'variance' });
    out.htmlFor = `sigma-${i}`;
    const error = document.createElement('p');
    Object.assign(error, { id: `sigma-${i}-error`, className: 'error' });
    error.setAttribute('aria-live', 'polite');
    wrap.append(label, input, out, error);
    return wrap;
  }));
}

/** Text for a control from its configuration value. */
function controlText(field, value) {
  switch (field.kind) {
    case 'poles': return value.map(poleText).join(', ');
    case 'vector': return vectorText(value);
    case 'matrix': return matrixText(value);
    default: return String(value);
  }
}

/** Sets every control from a configuration. */
export function fillForm(config) {
  for (const f of fields()) {
    const input = byId(f.id);
    const value = getPath(config, f.path);
    if (f.kind === 'checkbox') input.checked = Boolean(value);
    else if (value === undefined) { if (f.kind !== 'matrix') input.value = ''; }
    else input.value = controlText(f, value);
  }
  syncSliders();
  syncDerived();
}

/** Moves each slider to its number input's value. */
export function syncSliders() {
  for (const [sliderId, s] of Object.entries(SLIDERS)) {
    const v = Number(byId(s.target).value);
    if (Number.isFinite(v)) byId(sliderId).value = String(s.toSlider(v));
    byId(sliderId).setAttribute('aria-valuetext', byId(s.target).value);
  }
}

/** The control a slider mirrors (its number input), or `id` itself. */
export function controlOf(id) {
  return Object.hasOwn(SLIDERS, id) ? SLIDERS[id].target : id;
}

/** Copies a moved slider's value into its number input; returns true when `el` was a slider. */
export function syncFromSlider(el) {
  const s = SLIDERS[el.id];
  if (!s) return false;
  byId(s.target).value = s.fromSlider(Number(el.value));
  el.setAttribute('aria-valuetext', byId(s.target).value);
  return true;
}

/** Updates what depends on other controls: σ² read-outs, visibility, enabled state and input limits. */
export function syncDerived() {
  states().forEach((_, i) => {
    const v = Number(byId(`sigma-${i}`).value);
    byId(`sigma-${i}-var`).value = Number.isFinite(v) ? `σ² = ${fmt(v * v, 3)}` : '';
  });
  byId('chirp-fields').hidden = byId('exc-kind').value !== 'chirp';
  byId('meas-counts-field').hidden = byId('meas-kind').value !== 'rig';
  const counts = Number(byId('meas-counts').value);
  byId('meas-counts-step').value = Number.isInteger(counts) && counts > 0 ? `step 2π/${counts} = ${fmt((2 * Math.PI / counts) * 1000, 3)} mrad` : '';
  const explicit = isExplicit();
  byId('explicit-fields').hidden = !explicit;
  for (const id of ['poles-sub1', 'poles-sub2']) byId(id).disabled = explicit;
  const samples = Number(byId('samples').value);
  const length = Number(byId('window-length').value);
  if (Number.isInteger(samples)) byId('window-length').max = String(samples);
  // The slider's range only; the module checks M against the window (validateConfig).
  if (Number.isInteger(length)) byId('pf-order').max = String(length);
}

/** Parses whitespace-, comma- or semicolon-separated numbers; throws a message naming the field. */
function parseNumbers(text, path) {
  const tokens = text.split(/[\s,;]+/).filter(Boolean);
  return tokens.map((t) => {
    const v = Number(t);
    if (!Number.isFinite(v)) throw new Error(`${path} has "${t}", which is not a number`);
    return v;
  });
}

/** Parses a matrix typed as one row per line. */
function parseMatrix(text, path) {
  const lines = text.split(/\n|;/).map((l) => l.trim()).filter(Boolean);
  if (!lines.length) throw new Error(`${path} is empty: type one row per line`);
  return lines.map((l) => parseNumbers(l, path));
}

/**
 * The message for an empty number input. A browser also reports text it cannot read as a number
 * as empty (badInput), without the text: "abc", or a number beyond what one holds (1e400).
 */
function emptyMessage(field, input) {
  return input.validity?.badInput ? `${field.path} is not a number the browser can read (letters, or beyond ±1.8e308)` : `${field.path} is empty: enter a number`;
}

/** Reads one control into a configuration value; throws an Error naming the field path. */
function readControl(field, input, parsePoles) {
  const raw = input.value.trim();
  switch (field.kind) {
    case 'checkbox': return input.checked;
    case 'select': return input.value;
    case 'poles': return parsePoles(raw, field.n, field.path).map(([re, im]) => (im === 0 ? re : [re, im]));
    case 'matrix': return parseMatrix(raw, field.path);
    case 'vector': {
      const v = parseNumbers(raw, field.path);
      if (v.length !== field.n) throw new Error(`${field.path} must have ${field.n} numbers (got ${v.length})`);
      return v;
    }
    case 'int': {
      if (raw === '') throw new Error(emptyMessage(field, input));
      const v = Number(raw);
      if (field.max !== undefined) {
        if (!Number.isInteger(v) || v < field.min || v > field.max) throw new Error(`${field.path} must be a whole number between ${field.min} and ${field.max} (got "${raw}")`);
        return v;
      }
      // The setting's own range is checked by the module; here only what a number can hold.
      if (!Number.isInteger(v) || v < field.min) throw new Error(`${field.path} must be a whole number of at least ${field.min} (got "${raw}")`);
      if (v > Number.MAX_SAFE_INTEGER) throw new Error(`${field.path} is far too large (got "${raw}")`);
      return v;
    }
    default: {
      if (raw === '') throw new Error(emptyMessage(field, input));
      const v = Number(raw);
      if (!Number.isFinite(v)) throw new Error(`${field.path} must be a number (got "${raw}")`);
      return v;
    }
  }
}

/** Reads the controls over a copy of `base`; returns the configuration and any field errors (a module trap is rethrown). */
export function readForm(base, parsePoles) {
  const config = clone(base);
  const errors = [];
  for (const f of fields()) {
    if (f.when && !f.when()) continue;
    try {
      setPath(config, f.path, readControl(f, byId(f.id), parsePoles));
    } catch (e) {
      if (isTrap(e)) throw e;
      errors.push({ id: f.id, message: e?.message ?? String(e) });
    }
  }
  if (config.target.kind !== 'explicit') delete config.target.explicit;
  return { config, errors };
}

/** The control a field path of an error message belongs to ("initialGain" → gain-sub1), or null. */
export function fieldIdForPath(path) {
  const exact = fields().find((f) => f.path === path);
  if (exact) return exact.id;
  const inside = fields().find((f) => f.path.startsWith(`${path}.`) || f.path.startsWith(`${path}[`));
  if (inside) return inside.id;
  const parent = fields().find((f) => path.startsWith(`${f.path}.`) || path.startsWith(`${f.path}[`));
  return parent ? parent.id : null;
}

/** Shows each error beside its control, in the words of the page (labels, not paths), and marks the control invalid. */
export function showErrors(errors) {
  for (const { id, message } of errors) {
    const out = byId(`${id}-error`);
    if (out) out.textContent = inWords(message, fields());
    byId(id)?.setAttribute('aria-invalid', 'true');
    byId(id)?.closest('details:not([open])')?.setAttribute('open', ''); // an error is shown where it can be seen
  }
}

/** Clears every field error. */
export function clearErrors() {
  for (const f of fields()) {
    const out = byId(`${f.id}-error`);
    if (out && out.textContent) out.textContent = '';
    byId(f.id)?.removeAttribute('aria-invalid');
  }
}
