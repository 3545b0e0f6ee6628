// The "Own data" tab: a recorded experiment from a CSV (or the CLI's JSON) file, by file picker,
// drag-and-drop or a shipped sample; the columns, window, poles, method and validation chosen
// here. Parsing, identification with every estimator, validation and the bootstrap run in a
// worker (ownrunner.js → ownworker.js, the own-data module pkg/ddpp_own.js), which posts the
// identification first and the validated result after; the page draws the charts it sends with
// the lab module (drawChart, chartSvg). A file or a setting that is wrong gets a message naming
// the line and column or the field, and the last good result stays on screen. The parsed data
// stay in the worker: the page keeps only the file's text, to parse it again in a fresh worker.

import { isTrap, loadOwnDataModule } from './engine.js';
import { sizeCanvas } from './figures.js';
import { download } from './exports.js';
import { el, setChildren, matrixElement } from './tables.js';
import { fmt, fmtComplex, poleText } from './format.js';
import { OwnRunner } from './ownrunner.js';
import { invalid, controlOf } from './wire.js';
import { testHooksWanted } from './testhooks.js';
import { byId } from './ui.js';
import { schema } from './schema.js';
import { inWords, labelOf } from './fieldwords.js';

/** What the tab keeps between events. */
const own = {
  mod: null, // the lab module's exports (drawChart, chartSvg, parsePoles, defaultPoles, ownSettings)
  instances: 0,
  runner: null,
  limits: null,
  settings: null, // ownSettings(): defaults and ranges
  key: null, // the worker's record whose settings are on screen
  summary: null, // its summary()
  source: null, // {text, name} of that file (the delimiter is re-read on a change)
  validation: null, // {key, summary, name} of the second file
  shown: null, // {result, charts, request, key, validationKey, final} on screen
  good: null, // the last final result (what a failure of the validation phase goes back to)
  renderCount: 0, // results rendered (partial and final)
  finalCount: 0, // final results rendered
  pending: false,
  loading: 0, // loads in progress
  explicit: null, // {ad, bd} of a JSON file with an explicit target
  trapNext: false, // test hook: make the next identification trap the worker, to exercise the recovery
  startedAt: 0,
  firstMs: null, // ms from the request to the identification on screen
  ms: null, // ms from the request to the final result on screen
  lastOutcome: null,
  drawMs: {}, // ms of the last drawing of each figure
  drawQueue: [], // figures still to draw, one per animation frame
  drawScheduled: false,
  renderMs: null, // ms of the last render (tables and figures)
};

/** Writes the tab's status line (a polite live region); kind 'ok' | 'error' | 'info'. */
function setFileStatus(text, kind = 'info') {
  const s = byId('own-file-status');
  if (s.textContent !== text) s.textContent = text;
  s.dataset.kind = kind;
}

/** Shows an error about the settings beside them (the result on screen stays). */
function setError(text) {
  const e = byId('own-error');
  if (e.textContent !== text) e.textContent = text;
}

/** Shows the progress row with `text` (fraction in [0, 1]; null hides it). */
function setProgress(fraction, text) {
  const row = byId('own-progress-row');
  row.hidden = fraction === null;
  if (fraction === null) return;
  byId('own-progress').value = fraction;
  byId('own-progress-text').textContent = text;
}

/** Sets the whole-number settings' min and max (the spinners' bounds) from the module's ranges (ownSettings().ranges: [field, [lo, hi]]). */
function applyRanges(ranges) {
  for (const [key, [lo, hi]] of ranges) {
    const id = FIELD_CONTROLS.find(([field]) => field === key)?.[1];
    const input = id ? byId(id) : null;
    if (!input) continue;
    input.min = String(lo);
    input.max = String(hi);
  }
}

/** Loads the lab module's exports (the page's instance first; a fresh one after a trap). */
async function loadModule(fresh) {
  own.instances += 1;
  const mod = await loadOwnDataModule(fresh, own.instances);
  own.mod = mod;
  own.limits = schema().dataset;
  own.settings = mod.ownSettings();
  applyRanges(own.settings.ranges);
}

/** Size in words ("21.0 MB"). */
function megabytes(bytes) {
  return `${(bytes / 1e6).toFixed(1)} MB`;
}

/** Throws when a File is over the size limit. */
function checkSize(file) {
  if (file.size > own.limits.maxBytes) {
    throw new Error(`${file.name} is too large: ${megabytes(file.size)}, more than the limit of ${own.limits.maxBytes / (1024 * 1024)} MiB; use a shorter record`);
  }
}

/** The message of a failed outcome. */
function failureText(outcome) {
  return outcome.error?.message ?? `the job ended: ${outcome.status}`;
}

/** Parses a text (or a File, read in the worker) there; on success its record replaces the one on screen. */
async function loadText(text, name) {
  const delimiter = byId('own-delimiter').value;
  setFileStatus(`Reading ${name} (${megabytes(typeof text === 'string' ? text.length : text.size)})…`);
  own.startedAt = performance.now();
  const outcome = await loading(own.runner.load({ text, name, delimiter }));
  if (outcome.status === 'superseded') return false;
  if (outcome.status !== 'done') {
    const kept = own.key !== null ? ' The data and result on screen are from the last file that loaded.' : '';
    setFileStatus(outcome.status === 'cancelled' ? `Not loaded: cancelled.${kept}` : `Not loaded: ${failureText(outcome)}.${kept}`, 'error');
    return false;
  }
  if (own.key !== null && own.key !== own.shown?.key) own.runner.drop(own.key);
  own.key = outcome.key;
  own.source = { text, name };
  own.summary = outcome.summary;
  fillSettings(own.summary);
  const s = own.summary;
  const cols = s.columns.length;
  const how = s.format === 'json' ? 'the CLI\'s JSON' : `CSV, ${s.delimiter}-separated${s.decimalComma ? ', decimal commas' : ''}`;
  setFileStatus(`Loaded ${s.name}: ${s.rows} rows, ${cols} column${cols === 1 ? '' : 's'} (${how}).`, 'ok');
  setChildren(byId('own-file-warnings'), s.warnings.map((w) => el('li', { cls: 'warning', text: `⚠ ${w}` })));
  byId('card-own-settings').hidden = false;
  identifyNow(true);
  return true;
}

/** Awaits a load, during which no identification starts (it would supersede the load; the load starts one when it ends). */
async function loading(promise) {
  own.loading += 1;
  try {
    return await promise;
  } finally {
    own.loading -= 1;
  }
}

/** Handles a File from the picker or a drop: its size is checked here, its text is read in the worker. */
async function loadFile(file) {
  if (!file) return;
  try {
    checkSize(file);
  } catch (e) {
    const kept = own.key !== null ? ' The data and result on screen are from the last file that loaded.' : '';
    setFileStatus(`Not loaded: ${e?.message ?? e}.${kept}`, 'error');
    return;
  }
  await loadText(file, file.name);
}

/** Loads the second file, to validate on. */
async function loadValidationFile(file) {
  if (!file) return;
  const status = byId('own-validate-status');
  try {
    checkSize(file);
  } catch (e) {
    status.textContent = `Not loaded: ${e?.message ?? e}.`;
    return;
  }
  status.textContent = `Reading ${file.name}…`;
  const outcome = await loading(own.runner.load({ text: file, name: file.name, delimiter: byId('own-delimiter').value }));
  if (outcome.status === 'superseded') return;
  if (outcome.status !== 'done') {
    status.textContent = `Not loaded: ${failureText(outcome)}.${own.validation ? ` The validation file is still ${own.validation.name}.` : ''}`;
    return;
  }
  if (own.validation && own.validation.key !== own.shown?.validationKey) own.runner.drop(own.validation.key);
  own.validation = { key: outcome.key, summary: outcome.summary, name: file.name };
  status.textContent = `Validating on ${file.name}: ${outcome.summary.rows} rows.`;
  byId('own-validation').value = 'file';
  showValidationFields();
  identifyNow(true);
}

/** Fetches a shipped sample and loads it. */
async function loadSample() {
  const name = byId('own-sample').value;
  setFileStatus(`Loading the sample ${name}…`);
  let text;
  try {
    const r = await fetch(`samples/${encodeURIComponent(name)}`);
    if (!r.ok) throw new Error(`HTTP ${r.status}`);
    text = await r.text();
  } catch (e) {
    setFileStatus(`The sample ${name} could not be fetched (${e?.message ?? e}).`, 'error');
    return;
  }
  await loadText(text, name);
}

/** The role select of every column, in column order. */
function roleSelects() {
  return [...byId('own-roles').querySelectorAll('select')];
}

/** Fills the validation settings from the module's defaults (once, at start). */
function fillValidationDefaults() {
  const s = own.settings;
  // "automatic": no validation field in the request, as the CLI without a validation flag.
  byId('own-validation').value = 'auto';
  byId('own-fraction').value = String(s.validation.fraction);
  byId('own-part').value = s.validation.part;
  byId('own-folds').value = String(s.validation.folds);
  byId('own-horizon').value = String(s.validation.horizon);
  byId('own-lags').value = String(s.validation.lags);
  byId('own-all-models').checked = s.validation.allModels;
  byId('own-resamples').value = String(s.bootstrap.resamples);
  byId('own-block').value = s.bootstrap.blockLength === undefined ? '' : String(s.bootstrap.blockLength);
  byId('own-seed').value = String(s.bootstrap.seed);
  byId('own-scaling').value = s.scaling;
  byId('own-instrument-lag').value = String(s.instrumentLag);
  showValidationFields();
}

/** Sets the validation and bootstrap fields that `v` and `b` (request parts) name. */
function fillValidationFrom(v, b) {
  const set = (id, x) => { if (x !== undefined && x !== null) byId(id).value = String(x); };
  set('own-validation', v.kind);
  set('own-fraction', v.fraction);
  set('own-part', v.part);
  set('own-folds', v.folds);
  set('own-horizon', v.horizon);
  set('own-lags', v.lags);
  if (typeof v.allModels === 'boolean') byId('own-all-models').checked = v.allModels;
  set('own-resamples', b.resamples);
  set('own-block', b.blockLength);
  set('own-seed', b.seed);
  showValidationFields();
}

/** Shows only the fields of the chosen validation kind. */
function showValidationFields() {
  const kind = byId('own-validation').value;
  for (const e of byId('own-validation-settings').querySelectorAll('[data-own-when]')) e.hidden = !e.dataset.ownWhen.split(' ').includes(kind);
}

/** Builds the column-role grid and fills the settings from a data set's suggestion. */
function fillSettings(summary) {
  const s = summary.suggestion;
  const rows = summary.columns.map((c, i) => {
    const id = `own-role-${i}`;
    const label = el('label', { text: c.missing ? `${c.name} (${c.missing} empty)` : c.name, attrs: { title: c.name } });
    label.htmlFor = id;
    const select = document.createElement('select');
    select.id = id;
    select.dataset.column = c.name;
    for (const [value, text] of [['', '—'], ['state', 'state'], ['input', 'input'], ['time', 'time']]) {
      const o = document.createElement('option');
      o.value = value;
      o.textContent = text;
      select.append(o);
    }
    select.value = s.states.includes(c.name) ? 'state' : s.inputs.includes(c.name) ? 'input' : s.time === c.name ? 'time' : '';
    select.addEventListener('change', () => onRoleChange(select));
    return el('div', { cls: `own-role ${select.value}` }, [label, select]);
  });
  byId('own-roles').replaceChildren(...rows);
  byId('own-h').value = s.samplingPeriod ?? '';
  byId('own-start').value = String(s.start ?? 0);
  byId('own-length').value = s.length ?? '';
  byId('own-method').value = s.method ?? 'tls';
  byId('own-order').value = String(s.prefilterOrder ?? 1);
  byId('own-noise').value = (s.noiseStd ?? []).map((x) => (x === null ? '?' : String(x))).join(', ');
  own.explicit = s.ad && s.bd ? { ad: s.ad, bd: s.bd } : null;
  const explicitOption = byId('own-target').querySelector('option[value="explicit"]');
  explicitOption.hidden = !own.explicit;
  byId('own-target').value = own.explicit ? 'explicit' : s.target ?? '';
  byId('own-poles').disabled = Boolean(own.explicit);
  byId('own-poles').value = (s.poles ?? []).map(poleText).join(', ');
  // The file's own estimator settings (a JSON input may carry them), else the defaults; its
  // validation and bootstrap settings where it has them, else what is on screen.
  byId('own-scaling').value = s.scaling ?? own.settings.scaling;
  byId('own-instrument-lag').value = String(s.instrumentLag ?? own.settings.instrumentLag);
  fillValidationFrom(s.validation ?? {}, s.bootstrap ?? {});
  updateCounts();
  const hint = summary.commentSamplingPeriod ? `The file's comment gives h = ${summary.commentSamplingPeriod} s.` : s.time ? `Blank: h from the time column ${s.time}.` : 'Blank: no sampling period (times are sample numbers).';
  byId('own-h-hint').textContent = hint;
}

/** The chosen columns by role. */
function roles() {
  const out = { states: [], inputs: [], time: null };
  for (const s of roleSelects()) {
    if (s.value === 'state') out.states.push(s.dataset.column);
    else if (s.value === 'input') out.inputs.push(s.dataset.column);
    else if (s.value === 'time') out.time = s.dataset.column;
  }
  return out;
}

/** A column's role changed: one time column at most, poles refilled when n changes. */
function onRoleChange(select) {
  const before = own.lastStateCount ?? roles().states.length;
  if (select.value === 'time') for (const s of roleSelects()) if (s !== select && s.value === 'time') s.value = '';
  for (const s of roleSelects()) s.parentElement.className = `own-role ${s.value}`;
  const n = roles().states.length;
  if (n !== before && !own.explicit && n > 0 && n <= own.limits.maxStates) {
    byId('own-poles').value = own.mod.defaultPoles(n).map(poleText).join(', ');
    byId('own-noise').value = '';
  }
  updateCounts();
  scheduleIdentify();
}

/** Shows how many poles the states need. */
function updateCounts() {
  const n = roles().states.length;
  own.lastStateCount = n;
  byId('own-pole-count').textContent = `${n} for ${n} state${n === 1 ? '' : 's'}`;
}

/** The field path of a refusal (its `field`: the module's, or invalid()'s) → the control to mark. */
const FIELD_CONTROLS = [
  ['states', 'own-roles'], ['inputs', 'own-roles'], ['time', 'own-roles'], ['x0', 'own-roles'], ['u0', 'own-roles'],
  ['poles', 'own-poles'],
  ['target', 'own-target'], ['ad', 'own-target'], ['bd', 'own-target'],
  ['start', 'own-start'],
  ['length', 'own-length'],
  ['prefilterOrder', 'own-order'],
  ['noiseStd', 'own-noise'],
  ['samplingPeriod', 'own-h'],
  ['validation.kind', 'own-validation'], ['validation file', 'own-validation'],
  ['validation.fraction', 'own-fraction'],
  ['validation.folds', 'own-folds'],
  ['validation.horizon', 'own-horizon'],
  ['validation.lags', 'own-lags'],
  ['bootstrap.resamples', 'own-resamples'],
  ['bootstrap.blockLength', 'own-block'],
  ['bootstrap.seed', 'own-seed'],
  ['instrumentLag', 'own-instrument-lag'],
];

/** Marks the control of `field` (aria-invalid) and clears the others; a request's path (`request.poles`) counts as its field. */
function markInvalid(field) {
  const bare = typeof field === 'string' ? field.replace(/^request\./, '') : null;
  const id = controlOf(bare, FIELD_CONTROLS);
  for (const [, control] of FIELD_CONTROLS) {
    const c = byId(control);
    if (control === id) c.setAttribute('aria-invalid', 'true');
    else c.removeAttribute('aria-invalid');
  }
}

/** The range [low, high] the module gives for a whole-number field, or [0, 2³²−1]. */
function rangeOf(field) {
  const r = own.settings.ranges.find(([name]) => name === field);
  return r ? r[1] : [0, 4294967295];
}

/** Reads the validation, bootstrap and estimator settings into `request` (throws naming the field). */
function readValidation(request, whole) {
  const kind = byId('own-validation').value;
  const v = { kind, part: byId('own-part').value, allModels: byId('own-all-models').checked };
  const fraction = byId('own-fraction').value.trim();
  const f = Number(fraction);
  if (fraction === '' || !Number.isFinite(f) || f <= 0 || f >= 1) throw invalid('validation.fraction', `must be a fraction between 0 and 1, e.g. 0.3 (got "${fraction.slice(0, 40)}")`, fraction.slice(0, 40));
  v.fraction = f;
  v.folds = whole('own-folds', 'validation.folds', true);
  v.horizon = whole('own-horizon', 'validation.horizon', true);
  v.lags = whole('own-lags', 'validation.lags', true);
  if (kind === 'file' && !own.validation) throw invalid('validation.kind', 'is "file" but no validation file was given: choose one, or validate on a held-out part', 'file');
  if (kind === 'auto') {
    // Left to the module (k-fold when the window is long enough, else none, said in a note)
    // unless a setting differs from its default: then k-fold is asked for explicitly.
    const d = own.settings.validation;
    const defaults = v.folds === d.folds && v.horizon === d.horizon && v.lags === d.lags && v.allModels === d.allModels;
    if (!defaults) request.validation = { ...v, kind: 'folds' };
  } else {
    request.validation = v;
  }
  const b = { resamples: whole('own-resamples', 'bootstrap.resamples', true), seed: whole('own-seed', 'bootstrap.seed', true) };
  const block = whole('own-block', 'bootstrap.blockLength', false);
  if (block !== undefined) {
    if (block < 1) throw invalid('bootstrap.blockLength', `must be at least 1 row (got ${block})`, block);
    b.blockLength = block;
  }
  request.bootstrap = b;
  request.scaling = byId('own-scaling').value;
  request.instrumentLag = whole('own-instrument-lag', 'instrumentLag', true);
}

/** Reads the settings into a request (throws an Error naming the field for a bad value). */
function readRequest() {
  const r = roles();
  const request = { states: r.states, inputs: r.inputs, method: byId('own-method').value };
  if (r.time) request.time = r.time;
  /** A whole number of field `id` in the module's range of `field` (required: blank refused). */
  const whole = (id, field, required = false) => {
    const t = byId(id).value.trim();
    if (t === '') {
      if (required) throw invalid(field, 'must be a whole number (got nothing)', '');
      return undefined;
    }
    const v = Number(t);
    const [low, high] = rangeOf(field);
    if (!Number.isInteger(v) || v < low || v > high) throw invalid(field, `must be a whole number between ${low} and ${high} (got "${t.slice(0, 40)}")`, t.slice(0, 40));
    return v;
  };
  request.start = whole('own-start', 'start') ?? 0;
  const length = whole('own-length', 'length');
  if (length !== undefined) request.length = length;
  request.prefilterOrder = whole('own-order', 'prefilterOrder') ?? 1;
  const h = byId('own-h').value.trim();
  if (h !== '') {
    const v = Number(h);
    if (!Number.isFinite(v)) throw invalid('samplingPeriod', `must be a number of seconds (got "${h.slice(0, 40)}")`, h.slice(0, 40));
    request.samplingPeriod = v;
  }
  if (own.explicit && byId('own-target').value === 'explicit') {
    request.ad = own.explicit.ad;
    request.bd = own.explicit.bd;
  } else {
    request.poles = own.mod.parsePoles(byId('own-poles').value, r.states.length, 'poles');
    const target = byId('own-target').value;
    if (target === 'canonical' || target === 'data') request.target = target;
  }
  const noise = byId('own-noise').value.trim();
  if (noise !== '') {
    request.noiseStd = noise.split(',').map((t, i) => {
      const x = t.trim();
      if (x === '' || x === '?') return null;
      const v = Number(x);
      if (!Number.isFinite(v)) throw invalid(`noiseStd[${i}]`, `must be a number, or ? to estimate it (got "${x.slice(0, 40)}")`, x.slice(0, 40));
      return v;
    });
  }
  readValidation(request, whole);
  return request;
}

/** Schedules an identification on the next animation frame (repeated calls coalesce). */
function scheduleIdentify() {
  if (own.pending) return;
  own.pending = true;
  requestAnimationFrame(() => {
    own.pending = false;
    identifyNow(false);
  });
}

/** Starts an identification of the settings on screen (never throws). */
function identifyNow(fromLoad) {
  identify(fromLoad).catch((e) => setError(`internal error (please report): ${e?.message ?? e}`));
}

/** The settings whose field, bare at the start of a message ("instrumentLag must …"), is named by its control's label. */
const BARE_FIELDS = ['start', 'length', 'prefilterOrder', 'samplingPeriod', 'instrumentLag'];

/**
 * `message` in the tab's words: every settings path ("validation.folds") and a bare field
 * opening it ("instrumentLag") replaced by the label of the control that edits it ("Folds K"),
 * as the lab's errors are (fieldwords.js).
 */
function ownWords(message, field) {
  const text = inWords(message, FIELD_CONTROLS.map(([path, id]) => ({ id, path })));
  const bare = BARE_FIELDS.includes(field) && text.startsWith(`${field} `) ? FIELD_CONTROLS.find(([path]) => path === field) : null;
  const label = bare ? labelOf(bare[1]) : '';
  return label ? `${label}${text.slice(field.length)}` : text;
}

/** What a refused setting says (`error`: an Error or outcome error, or a message), and the control its `field` marks. */
function refuse(error) {
  const field = typeof error === 'string' ? null : error?.field;
  const message = ownWords(typeof error === 'string' ? error : error?.message ?? String(error), field);
  markInvalid(field);
  setError(`Not updated: ${message}.${own.shown ? ' The result shown is from the last valid setting.' : ''}`);
}

/** Words for a progress stage of the module. */
function stageText(phase, stage) {
  if (phase === 1) return 'identifying with every estimator';
  if (stage === 'validate') return 'validating every gain';
  if (stage === 'bootstrap') return 'bootstrapping';
  return 'validating';
}

/** Runs every estimator for the settings in the worker; renders the identification, then the validated result. */
async function identify(fromLoad) {
  if (own.key === null || own.loading > 0) return;
  let request;
  try {
    request = readRequest();
  } catch (e) {
    if (isTrap(e)) {
      await loadModule(true);
      refuse('the computation engine crashed while reading the settings and was restarted; try again');
      return;
    }
    refuse(e);
    return;
  }
  if (!fromLoad) own.startedAt = performance.now();
  const key = own.key;
  const validationKey = request.validation?.kind === 'file' ? own.validation?.key ?? null : null;
  const trap = own.trapNext;
  own.trapNext = false;
  const generation = (own.identifications = (own.identifications ?? 0) + 1);
  setProgress(0, 'identifying with every estimator…');
  byId('own-export-json').disabled = true;
  const outcome = await own.runner.identify({ key, validationKey, request, trap }, {
    onProgress: ({ phase, stage, fraction }) => setProgress(phase === 1 ? 0.5 * fraction : 0.5 + 0.5 * fraction, `${stageText(phase, stage)}… ${Math.round(100 * fraction)} %`),
    onPartial: ({ result, charts }) => {
      own.firstMs = performance.now() - own.startedAt;
      accept({ result, charts, request, key, validationKey, final: false });
    },
    onRestart: () => setFileStatus('The computation engine crashed (an internal error: please report it) and was restarted; computing again.', 'error'),
  });
  own.lastOutcome = { status: outcome.status, restarts: outcome.restarts };
  if (outcome.status === 'superseded') {
    // Superseded by a newer identification, which owns the progress row and the export now; or
    // by a load (a file, a validation file), which may fail and start none: then this run's
    // state is undone, as for a cancel.
    if (own.identifications === generation) {
      setProgress(null);
      byId('own-export-json').disabled = false;
      if (outcome.partial && own.good) show(own.good);
      else if (outcome.partial) hideResult();
    }
    return;
  }
  setProgress(null);
  byId('own-export-json').disabled = false;
  if (outcome.status === 'done') {
    own.ms = performance.now() - own.startedAt;
    if (!outcome.partial) own.firstMs = own.ms;
    if (outcome.restarts) setFileStatus(`The computation engine crashed (an internal error: please report it) and was restarted; the result shown is of the setting on screen.`, 'ok');
    accept({ result: outcome.result, charts: outcome.charts, request, key, validationKey, final: true });
    return;
  }
  // Cancelled or failed: back to the last good result, if a partial one replaced it.
  if (outcome.partial && own.good) show(own.good);
  else if (outcome.partial) hideResult();
  if (outcome.status === 'cancelled') {
    setError(`Cancelled.${own.shown ? ' The result shown is from the last setting that completed.' : ''}`);
    return;
  }
  if (outcome.error?.trap) setFileStatus(`${outcome.error.message}. The data and result on screen are the last that worked.`, 'error');
  refuse(outcome.error ? { ...outcome.error, message: failureText(outcome) } : failureText(outcome));
}

/** Takes a result (partial or final) and puts it on screen. */
function accept(shown) {
  if (shown.final) {
    markInvalid(null);
    setError('');
    const old = own.good;
    own.good = shown;
    // The records of older results are no longer needed in the worker.
    for (const k of [old?.key, old?.validationKey]) {
      if (k !== null && k !== undefined && k !== own.key && k !== own.validation?.key && k !== shown.key && k !== shown.validationKey) own.runner.drop(k);
    }
  }
  show(shown);
}

/** Shows `shown` (the result and its charts) in the cards. */
function show(shown) {
  own.shown = shown;
  render();
}

/** Hides the result cards (a partial result was shown and no earlier one exists). */
function hideResult() {
  own.shown = null;
  for (const id of RESULT_CARDS) byId(id).hidden = true;
}

const RESULT_CARDS = ['card-own-result', 'card-own-advice', 'card-own-validation', 'card-own-predictions', 'card-own-loops', 'card-own-poles', 'card-own-residuals', 'card-own-diagnostics', 'card-own-estimators'];

/** Draws the figures (when visible) and fills the tables of the result on screen. */
function render() {
  const s = own.shown;
  if (!s) return;
  const t0 = performance.now();
  const r = s.result;
  for (const id of ['card-own-result', 'card-own-advice', 'card-own-poles', 'card-own-residuals', 'card-own-diagnostics', 'card-own-estimators', 'card-own-loops']) byId(id).hidden = false;
  byId('card-own-validation').hidden = !r.validation && s.final;
  byId('card-own-predictions').hidden = !(s.charts.predictions?.length > 0);
  fillStateSelect(byId('own-residual-state'), r.data.states);
  fillStateSelect(byId('own-prediction-state'), r.data.states);
  fillCloudSelect(s.charts.clouds ?? []);
  renderSummary(r);
  renderAdvice(s);
  renderValidation(s);
  renderDiagnostics(r);
  renderEstimators(r);
  drawFigures();
  own.renderMs = performance.now() - t0;
  own.renderCount += 1;
  if (s.final) own.finalCount += 1;
}

/** A state select, kept when the states are the same. */
function fillStateSelect(select, names) {
  const current = [...select.options].map((o) => o.textContent);
  if (current.length === names.length && current.every((t, i) => t === names[i])) return;
  const keep = Math.min(select.selectedIndex, names.length - 1);
  select.replaceChildren(...names.map((n, i) => {
    const o = document.createElement('option');
    o.value = String(i);
    o.textContent = n;
    return o;
  }));
  select.selectedIndex = Math.max(0, keep);
}

/** The cloud select: none, or the bootstrap cloud of one estimator (kept by label). */
function fillCloudSelect(clouds) {
  const select = byId('own-cloud');
  const labels = clouds.map((c) => c.label);
  const current = [...select.options].slice(1).map((o) => o.textContent);
  if (current.length === labels.length && current.every((t, i) => t === labels[i])) return;
  const before = select.value;
  const first = document.createElement('option');
  first.value = '';
  first.textContent = clouds.length ? 'none' : 'none (no bootstrap)';
  select.replaceChildren(first, ...labels.map((label, i) => {
    const o = document.createElement('option');
    o.value = String(i);
    o.textContent = label;
    return o;
  }));
  // The main solve's cloud by default (the first that names it), else the first.
  const main = own.shown?.result.label;
  const mainIndex = labels.findIndex((l) => l.startsWith(`bootstrap of ${main}:`));
  select.value = before !== '' && Number(before) < labels.length ? before : labels.length ? String(Math.max(0, mainIndex)) : '';
}

/** Most points of a line the page draws: about two per CSS pixel of the widest figure. */
const MAX_LINE_POINTS = 2000;

/**
 * A time-series chart with every line of more than MAX_LINE_POINTS points reduced to every k-th
 * one (gaps kept), so that a long record's prediction chart draws in one short task; the SVG
 * export draws the same thinned chart. null stays null.
 */
function thinned(chart) {
  const t = chart?.timeSeries;
  if (!t) return chart ?? null;
  const lines = t.lines.map((l) => {
    if (l.time.length <= MAX_LINE_POINTS) return l;
    const k = Math.ceil(l.time.length / MAX_LINE_POINTS);
    const keep = (v) => v.filter((x, i) => i % k === 0 || x === null || (i > 0 && v[i - 1] === null));
    return { ...l, time: keep(l.time), values: l.values.filter((_, i) => i % k === 0 || l.time[i] === null || (i > 0 && l.time[i - 1] === null)) };
  });
  return { timeSeries: { ...t, lines } };
}

/** The chart specification on a canvas: which chart of the result, with the page's options. */
function specOf(canvasId) {
  const c = own.shown?.charts;
  if (!c) return null;
  if (canvasId === 'own-fig-poles') return { poleMap: { ...c.poleMap.poleMap, zoom: byId('own-pole-zoom').checked } };
  if (canvasId === 'own-fig-residuals') return c.residuals[Number(byId('own-residual-state').value || 0)] ?? null;
  if (canvasId === 'own-fig-predictions') return thinned(c.predictions?.[Number(byId('own-prediction-state').value || 0)]);
  if (canvasId === 'own-fig-loops') {
    const cloud = c.clouds?.[Number(byId('own-cloud').value)];
    const chosen = byId('own-cloud').value !== '' && cloud ? [cloud] : [];
    return { poleMap: { ...c.closedLoops.poleMap, clouds: chosen, zoom: byId('own-loop-zoom').checked } };
  }
  return null;
}

const FIGURES = ['own-fig-poles', 'own-fig-residuals', 'own-fig-loops', 'own-fig-predictions'];

/**
 * Draws the figures of the result on screen, one per animation frame (a long record's chart
 * takes tens of milliseconds: together they would hold the main thread too long); repeated
 * calls coalesce into one pass. A canvas that is hidden is skipped.
 */
function drawFigures() {
  own.drawQueue = [...FIGURES];
  if (own.drawScheduled) return;
  own.drawScheduled = true;
  requestAnimationFrame(drawNextFigure);
}

/** Draws the next figure of the queue, and schedules the one after. */
function drawNextFigure() {
  own.drawScheduled = false;
  const id = own.drawQueue.shift();
  if (id === undefined || !own.shown) {
    own.drawQueue = [];
    return;
  }
  try {
    const canvas = byId(id);
    const spec = specOf(id);
    if (spec && canvas.clientWidth > 0) {
      const dpr = sizeCanvas(canvas);
      const t0 = performance.now();
      // As JSON text: read in one pass in the module, not element by element.
      own.mod.drawChart(canvas, JSON.stringify(spec), dpr);
      own.drawMs[id] = performance.now() - t0;
    }
  } catch (e) {
    if (isTrap(e)) loadModule(true).catch(() => {});
    else setError(`internal error (please report): ${e?.message ?? e}`);
  }
  if (own.drawQueue.length) {
    own.drawScheduled = true;
    requestAnimationFrame(drawNextFigure);
  }
}

/** The result's headline: method, data, h, noise levels and timing. */
function renderSummary(r) {
  byId('own-result-label').textContent = `— ${r.label}`;
  const d = r.data;
  const noise = r.noise.std.length
    ? r.noise.std.map((s, i) => `${fmt(s, 3)}${r.noise.estimated[i] ? '*' : ''}`).join(', ')
    : `unavailable (${r.noise.error ?? ''})`;
  const estimated = r.noise.estimated.some(Boolean) ? ' (* estimated from the data: lag-1 covariance of the one-step residuals)' : '';
  const timing = own.shown.final ? `every estimator, validated, in ${fmt(own.ms ?? 0, 3)} ms` : `identified in ${fmt(own.firstMs ?? 0, 3)} ms; validating…`;
  const text = `${d.name}: rows ${d.start} … ${d.start + d.length} (N = ${d.length}) of ${d.rows}; states ${d.states.join(', ')}; inputs ${d.inputs.join(', ')}; `
    + `h = ${fmt(d.samplingPeriod)} s (${d.samplingPeriodSource}); target ${r.target.kind}; σ = ${noise}${estimated}. `
    + `eig(Â + B̂F) = ${r.closedLoopPoles.map((p) => fmtComplex(p)).join(', ')}; ${timing}.`;
  byId('own-summary').textContent = text;
  setChildren(byId('own-matrices'), [matrixElement('F', r.f), matrixElement('T', r.t), matrixElement('Â', r.a), matrixElement('B̂', r.b)]);
}

/** The recommendation and the warnings in words, each with what to try. */
function renderAdvice(s) {
  const r = s.result;
  byId('own-validation-state').textContent = s.final ? (r.validation ? `— validated: ${r.validation.kind}` : '— not validated') : '— validating…';
  const rec = r.recommendation;
  byId('own-recommendation').textContent = rec.label ? `Recommended: ${rec.label}. ${rec.reason}` : `No solve can be recommended: ${rec.reason}`;
  const items = (r.advice ?? []).map((a) => el('li', { cls: a.kind === 'destabilises' ? 'warning danger' : 'warning' }, [
    document.createTextNode(`⚠ ${a.message}`),
    el('span', { cls: 'remedy', text: `What to try: ${a.remedy}` }),
  ]));
  if (r.validationNote) items.push(el('li', { cls: 'warning', text: `⚠ ${r.validationNote}` }));
  if (!items.length) items.push(el('li', { cls: 'ok', text: s.final ? 'No warning: the recommended gain keeps every credible model stable.' : 'Validating: the warnings follow.' }));
  setChildren(byId('own-advice'), items);
}

/** Mean of the finite numbers of `v`, or NaN. */
function mean(v) {
  const f = (v ?? []).filter(Number.isFinite);
  return f.length ? f.reduce((a, b) => a + b, 0) / f.length : NaN;
}

/** A fit in % as text. */
function fitText(v) {
  if (!v) return '—';
  const m = mean(v);
  return Number.isFinite(m) ? `${m.toFixed(1)} %` : '—';
}

/** The validation table: per estimator its fits, whiteness and closed loop on the validation model. */
function renderValidation(s) {
  const r = s.result;
  const v = r.validation;
  byId('own-validation-description').textContent = v ? `— ${v.description}` : s.final ? '' : '— validating…';
  if (!v) {
    setChildren(byId('own-validation-table'), [el('tbody', {}, [el('tr', {}, [el('td', { text: s.final ? 'No validation data.' : 'Validating…' })])])]);
    return;
  }
  const k = v.horizon;
  const head = el('thead', {}, [el('tr', {}, ['solve', '1-step fit', `${k}-step fit`, 'free-run fit', 'white residuals', 'ρ on the validation model', 'verdict'].map((t) => el('th', { text: t, attrs: { scope: 'col' } })))]);
  const rows = r.estimators.map((e) => {
    const ev = v.estimators.find((x) => x.label === e.label);
    const recommended = e.label === r.recommendation.label;
    const name = el('th', { text: `${e.label}${e.selected ? ' (main)' : ''}${recommended ? ' (recommended)' : ''}`, attrs: { scope: 'row' } });
    if (!ev || (!ev.fits && ev.error)) return el('tr', {}, [name, el('td', { cls: 'failed', text: ev?.error ?? e.error ?? 'not validated', attrs: { colspan: '6' } })]);
    const fits = ev.fits;
    const free = !fits ? '—' : fits.freeRun ? fitText(fits.freeRun) : `— (model unstable, ρ(Â) = ${fmt(fits.modelRadius, 4)})`;
    const white = ev.whiteness ? `${ev.whiteness.states.filter((x) => x.white).length} of ${ev.whiteness.states.length}` : '—';
    const loops = (ev.closedLoops ?? []).filter((l) => l.model.startsWith('the validation model'));
    const worst = loops.length ? Math.max(...loops.map((l) => l.spectralRadius)) : NaN;
    const stable = loops.length ? loops.every((l) => l.stable) : null;
    const verdict = e.verdict ? (e.verdict.stable ? 'stable' : 'UNSTABLE') + `: ${e.verdict.text}` : '—';
    return el('tr', { cls: recommended ? 'recommended' : '' }, [
      name,
      el('td', { text: fitText(fits?.oneStep) }),
      el('td', { text: fitText(fits?.kStep) }),
      el('td', { text: free }),
      el('td', { text: white }),
      el('td', { cls: stable === null ? '' : stable ? 'stable' : 'unstable', text: loops.length ? `${fmt(worst, 4)}${stable ? '' : ' unstable'}` : '—' }),
      el('td', { cls: e.verdict ? (e.verdict.stable ? 'stable' : 'unstable') : '', text: verdict }),
    ]);
  });
  setChildren(byId('own-validation-table'), [head, el('tbody', {}, rows)]);
  const b = r.bootstrap;
  byId('own-bootstrap-summary').textContent = b
    ? `Bootstrap: ${b.resamples} resamples of blocks of ${b.blockLength} rows (seed ${b.seed}), each estimator's gain on ${b.reference}; the cloud shows its closed-loop poles.`
    : 'No bootstrap (0 resamples).';
}

/** The informativity of the window (and after the prefilter) with the warnings. */
function renderDiagnostics(r) {
  const infos = [['window', r.informativity], [`after the prefilter (M = ${r.prefilterOrder})`, r.informativityPrefiltered]].filter(([, i]) => i);
  const head = el('thead', {}, [el('tr', {}, [el('th', { text: '', attrs: { scope: 'col' } }), ...infos.map(([t]) => el('th', { text: t, attrs: { scope: 'col' } }))])]);
  const rows = [
    ['rank of [X0P2; U0]', (i) => `${i.regressorRank} of ${i.regressorRankNeeded} needed`],
    ['cond([X0P2; U0])', (i) => fmt(i.regressorCondition, 3)],
    ['order of persistent excitation of u', (i) => `${i.excitationOrder} (tested to depth ${i.excitationDepthTested})`],
    ['fewest transitions N', (i) => `${i.minimumLength} (have ${i.samples})`],
    ['cond(Χ) of the main solve', () => fmt(r.diagnostics.conditionX, 3)],
    ['cond(T) of the main solve', () => fmt(r.diagnostics.conditionT, 3)],
  ];
  const body = el('tbody', {}, rows.map(([label, get]) => el('tr', {}, [el('th', { text: label, attrs: { scope: 'row' } }), ...infos.map(([, i]) => el('td', { text: get(i) }))])));
  setChildren(byId('own-diagnostics'), [head, body]);
  const warnings = r.warnings.length ? r.warnings.map((w) => el('li', { cls: 'warning', text: `⚠ ${w}` })) : [el('li', { cls: 'ok', text: 'The data determine the answer: full rank, well conditioned, exciting enough.' })];
  setChildren(byId('own-warnings'), warnings);
}

/** Every estimator in a table. */
function renderEstimators(r) {
  const head = el('thead', {}, [el('tr', {}, ['solve', 'eig(Â)', 'residual RMS per state', 'Δ[Â B̂] rel.', 'cond(T)'].map((t) => el('th', { text: t, attrs: { scope: 'col' } })))]);
  const body = el('tbody', {}, r.estimators.map((e) => {
    const name = el('th', { text: e.selected ? `${e.label} (main)` : e.label, attrs: { scope: 'row' } });
    if (!e.outcome) return el('tr', {}, [name, el('td', { cls: 'failed', text: e.error ?? 'failed', attrs: { colspan: '4' } })]);
    const o = e.outcome;
    return el('tr', { cls: e.selected ? 'selected' : '' }, [
      name,
      el('td', { text: o.modelPoles.map((p) => fmtComplex(p, 3)).join(', ') }),
      el('td', { text: o.residualRms.map((x) => fmt(x, 3)).join(', ') }),
      el('td', { text: fmt(o.modelDifference, 3) }),
      el('td', { text: fmt(o.conditionT, 3) }),
    ]);
  }));
  setChildren(byId('own-estimators'), [head, body]);
}

/** The file-name stem of a figure's export. */
function stemOf(canvasId) {
  const states = own.shown.result.data.states;
  if (canvasId === 'own-fig-poles') return 'ddpp-own-poles';
  if (canvasId === 'own-fig-loops') return 'ddpp-own-closed-loops';
  if (canvasId === 'own-fig-predictions') return `ddpp-own-predictions-${states[Number(byId('own-prediction-state').value || 0)] ?? 'x'}`;
  return `ddpp-own-residuals-${states[Number(byId('own-residual-state').value || 0)] ?? 'x'}`;
}

/** Exports a figure of the tab as PNG or SVG. */
function exportFigure(kind, canvasId) {
  const canvas = byId(canvasId);
  const spec = specOf(canvasId);
  if (!own.shown || !canvas || !spec) return;
  const stem = stemOf(canvasId).replace(/[^A-Za-z0-9_.-]/g, '_');
  if (kind === 'png') {
    canvas.toBlob((blob) => { if (blob) download(blob, `${stem}.png`); }, 'image/png');
    return;
  }
  const svg = own.mod.chartSvg(JSON.stringify(spec), Math.round(canvas.clientWidth), Math.round(canvas.clientHeight));
  download(new Blob([svg], { type: 'image/svg+xml' }), `${stem}.svg`);
}

/** Exports the result on screen in the CLI's JSON shape (every series), computed in the worker. */
async function exportJson() {
  const s = own.shown;
  if (!s || !s.final) return;
  const outcome = await own.runner.exportJson({ key: s.key, validationKey: s.validationKey, request: s.request });
  if (outcome.status !== 'done') {
    if (outcome.status !== 'superseded') setError(`The JSON could not be made: ${failureText(outcome)}.`);
    return;
  }
  download(new Blob([outcome.text], { type: 'application/json' }), 'ddpp-own-result.json');
}

/** Wires the drop zone: a file dropped anywhere on it loads like a picked one. */
function attachDrop(zone) {
  const over = (e) => {
    e.preventDefault();
    zone.classList.add('dragging');
  };
  zone.addEventListener('dragenter', over);
  zone.addEventListener('dragover', over);
  zone.addEventListener('dragleave', () => zone.classList.remove('dragging'));
  zone.addEventListener('drop', (e) => {
    e.preventDefault();
    zone.classList.remove('dragging');
    loadFile(e.dataTransfer?.files?.[0]).catch((err) => setFileStatus(`Not loaded: ${err?.message ?? err}.`, 'error'));
  });
}

/** Exposes hooks for the browser tests, only when the page was opened with the test flag (testhooks.js). */
function exposeHooks() {
  if (!testHooksWanted()) return;
  window.ddppOwnData = Object.freeze({
    get result() { return own.shown?.result ?? null; },
    get charts() { return own.shown?.charts ?? null; },
    /** The request of the result on screen (a copy). */
    get request() { return own.shown ? structuredClone(own.shown.request) : null; },
    get final() { return own.shown?.final ?? false; },
    get renderCount() { return own.renderCount; },
    get finalCount() { return own.finalCount; },
    get summary() { return own.summary; },
    get instances() { return own.instances; },
    get workersCreated() { return own.runner.workersCreated; },
    get hasWorker() { return own.runner.hasWorker; },
    get busy() { return own.runner.busy; },
    get lastOutcome() { return own.lastOutcome; },
    get errorText() { return byId('own-error').textContent; },
    /** Makes the next identification trap the worker's module (testhooks.js trapInstance), to test the recovery. */
    trapOnNextIdentify() { own.trapNext = true; },
    /** ms from the request (or the file) to the identification on screen, and to the final result. */
    get firstMs() { return own.firstMs; },
    get lastMs() { return own.ms; },
    /** ms of the last render, and of each figure's last drawing. */
    get renderMs() { return own.renderMs; },
    get drawMs() { return { ...own.drawMs }; },
    /** Whether every figure of the result on screen is drawn (none waits for a frame). */
    get drawn() { return own.drawQueue.length === 0 && !own.drawScheduled; },
  });
}

/** Starts the tab: loads the lab module's exports, creates the runner and wires the controls. */
export async function startOwnData() {
  const panel = byId('panel-owndata');
  if (!panel) return;
  await loadModule(false);
  own.runner = new OwnRunner();
  fillValidationDefaults();
  byId('own-file').addEventListener('change', (e) => {
    loadFile(e.target.files?.[0]).catch((err) => setFileStatus(`Not loaded: ${err?.message ?? err}.`, 'error'));
    e.target.value = '';
  });
  byId('own-validate-file').addEventListener('change', (e) => {
    loadValidationFile(e.target.files?.[0]).catch((err) => { byId('own-validate-status').textContent = `Not loaded: ${err?.message ?? err}.`; });
    e.target.value = '';
  });
  byId('own-load-sample').addEventListener('click', () => { loadSample().catch((err) => setFileStatus(`Not loaded: ${err?.message ?? err}.`, 'error')); });
  attachDrop(byId('own-drop'));
  const settings = byId('card-own-settings');
  settings.addEventListener('input', (e) => { if (!e.target.closest('#own-roles') && e.target.type !== 'file') scheduleIdentify(); });
  settings.addEventListener('change', (e) => {
    if (e.target.id === 'own-validation') showValidationFields();
    if ((e.target.tagName === 'SELECT' || e.target.type === 'checkbox') && !e.target.closest('#own-roles')) scheduleIdentify();
  });
  byId('own-delimiter').addEventListener('change', () => { if (own.source) loadText(own.source.text, own.source.name); });
  byId('own-cancel').addEventListener('click', () => { own.runner.cancel(); });
  for (const id of ['own-pole-zoom', 'own-loop-zoom', 'own-residual-state', 'own-prediction-state', 'own-cloud']) byId(id).addEventListener('change', drawFigures);
  byId('own-export-json').addEventListener('click', () => { exportJson().catch((e) => setError(`internal error (please report): ${e?.message ?? e}`)); });
  panel.addEventListener('click', (e) => {
    const b = e.target.closest?.('button[data-own-export]');
    if (b) exportFigure(b.dataset.ownExport, b.dataset.canvas);
  });
  if (typeof ResizeObserver === 'function') new ResizeObserver(() => drawFigures()).observe(panel);
  exposeHooks();
}
