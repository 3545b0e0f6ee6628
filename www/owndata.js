// The "Own data" tab: a recorded experiment from a CSV (or the CLI's JSON) file, by file picker,
// drag-and-drop or a shipped sample; the columns, window, poles and method chosen here; every
// estimator run by the module (Dataset.identify) and drawn by it (pole map, residuals). A file or
// a setting that is wrong gets a message naming the line and column or the field, and whatever
// is on screen stays as it was. The parsed data stay in the module: the page never sends the
// numbers back.

import { isTrap } from './engine.js';
import { sizeCanvas } from './figures.js';
import { download } from './exports.js';
import { el, setChildren, matrixElement } from './tables.js';
import { fmt, fmtComplex } from './format.js';

const GLUE = '../pkg/ddpp.js';
const byId = (id) => document.getElementById(id);

/** What the tab keeps between events. */
const own = {
  mod: null, // the module's exports (the page's first instance, or a fresh one after a trap)
  instances: 0,
  limits: null,
  dataset: null, // the module's Dataset of the file whose settings are on screen
  summary: null, // its summary()
  source: null, // {text, name, delimiter} of that file, to rebuild it after a trap
  result: null, // the identification on screen
  resultDataset: null, // the Dataset that computed it (draws its figures; may be an older file's)
  request: null, // the request of that result
  renderCount: 0, // results rendered
  pending: false,
  explicit: null, // {ad, bd} of a JSON file with an explicit target
  trapNext: false, // test hook: make the next identification trap, to exercise the recovery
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

/** Loads the module's exports (the page's instance first; a fresh one after a trap). */
async function loadModule(fresh) {
  own.instances += 1;
  const url = fresh ? `${GLUE}?owndata=${own.instances}` : GLUE;
  const mod = await import(url);
  await mod.default();
  own.mod = mod;
  own.limits = mod.datasetLimits();
}

/** Replaces a trapped module instance and rebuilds the data set and result on screen. */
async function recover(during) {
  console.warn(`ddpp own data: the module trapped while ${during}; loading a fresh instance`);
  await loadModule(true);
  own.dataset = null;
  own.resultDataset = null;
  if (own.source) {
    own.dataset = own.mod.parseDataset(own.source.text, own.source.name, own.source.delimiter);
    if (own.request) {
      try {
        own.result = own.dataset.identify(own.request);
        own.resultDataset = own.dataset;
      } catch {
        own.request = null;
      }
    }
  }
  if (!own.resultDataset) own.result = null;
  setFileStatus(`The computation engine crashed while ${during} (an internal error: please report it) and was restarted; the data and result on screen are the last that worked.`, 'error');
}

/** Runs `fn` on the module; a trap replaces the instance and rethrows a plain Error. */
async function guarded(during, fn) {
  try {
    return fn();
  } catch (e) {
    if (!isTrap(e)) throw e;
    await recover(during);
    throw new Error(`the computation engine crashed while ${during}`);
  }
}

/** Size in words ("21.0 MB"). */
function megabytes(bytes) {
  return `${(bytes / 1e6).toFixed(1)} MB`;
}

/** Reads a File after checking its size; resolves to its text. */
function readFile(file) {
  if (file.size > own.limits.maxBytes) {
    throw new Error(`${file.name} is too large: ${megabytes(file.size)}, more than the limit of ${own.limits.maxBytes / (1024 * 1024)} MiB; use a shorter record`);
  }
  return file.text();
}

/** Parses a text into a new Dataset; on success it replaces the one on screen. */
async function loadText(text, name) {
  const delimiter = byId('own-delimiter').value;
  let dataset;
  try {
    dataset = await guarded('reading the file', () => own.mod.parseDataset(text, name, delimiter));
  } catch (e) {
    const kept = own.dataset ? ' The data and result on screen are from the last file that loaded.' : '';
    setFileStatus(`Not loaded: ${e?.message ?? e}.${kept}`, 'error');
    return false;
  }
  if (own.dataset && own.dataset !== own.resultDataset) own.dataset.free();
  own.dataset = dataset;
  own.source = { text, name, delimiter };
  own.summary = dataset.summary();
  fillSettings(own.summary);
  const s = own.summary;
  const cols = s.columns.length;
  const how = s.format === 'json' ? 'the CLI\'s JSON' : `CSV, ${s.delimiter}-separated${s.decimalComma ? ', decimal commas' : ''}`;
  setFileStatus(`Loaded ${s.name}: ${s.rows} rows, ${cols} column${cols === 1 ? '' : 's'} (${how}).`, 'ok');
  setChildren(byId('own-file-warnings'), s.warnings.map((w) => el('li', { cls: 'warning', text: `⚠ ${w}` })));
  for (const id of ['card-own-settings']) byId(id).hidden = false;
  scheduleIdentify();
  return true;
}

/** Handles a File from the picker or a drop. */
async function loadFile(file) {
  if (!file) return;
  let text;
  try {
    text = await readFile(file);
  } catch (e) {
    const kept = own.dataset ? ' The data and result on screen are from the last file that loaded.' : '';
    setFileStatus(`Not loaded: ${e?.message ?? e}.${kept}`, 'error');
    return;
  }
  await loadText(text, file.name);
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
  byId('own-poles').value = (s.poles ?? []).map((p) => (typeof p === 'number' ? String(p) : fmtPole(p))).join(', ');
  updateCounts();
  const hint = summary.commentSamplingPeriod ? `The file's comment gives h = ${summary.commentSamplingPeriod} s.` : s.time ? `Blank: h from the time column ${s.time}.` : 'Blank: no sampling period (times are sample numbers).';
  byId('own-h-hint').textContent = hint;
}

/** A pole [re, im] as the pole field takes it. */
function fmtPole([re, im]) {
  if (im === 0) return String(re);
  return `${re}${im < 0 ? '-' : '+'}${Math.abs(im)}i`;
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
    byId('own-poles').value = own.mod.defaultPoles(n).map(fmtPole).join(', ');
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

/** Field of an error message → the control to mark. */
const FIELD_CONTROLS = [
  [/^states\b|^inputs\b|^time\b|^x0\b|^u0\b/, 'own-roles'],
  [/^poles\b/, 'own-poles'],
  [/^target\b|^ad\b|^bd\b/, 'own-target'],
  [/^start\b/, 'own-start'],
  [/^length\b/, 'own-length'],
  [/^prefilterOrder\b/, 'own-order'],
  [/^noiseStd/, 'own-noise'],
  [/^samplingPeriod\b/, 'own-h'],
];

/** Marks the control an error names (aria-invalid) and clears the others. */
function markInvalid(message) {
  const ids = FIELD_CONTROLS.filter(([re]) => re.test(message)).map(([, id]) => id);
  for (const [, id] of FIELD_CONTROLS) {
    const c = byId(id);
    if (ids.includes(id)) c.setAttribute('aria-invalid', 'true');
    else c.removeAttribute('aria-invalid');
  }
}

/** Reads the settings into a request (throws an Error naming the field for a bad number). */
function readRequest() {
  const r = roles();
  const request = { states: r.states, inputs: r.inputs, method: byId('own-method').value };
  if (r.time) request.time = r.time;
  const whole = (id, field) => {
    const t = byId(id).value.trim();
    if (t === '') return undefined;
    const v = Number(t);
    if (!Number.isInteger(v) || v < 0 || v > 4294967295) throw new Error(`${field} must be a whole number (got "${t.slice(0, 40)}")`);
    return v;
  };
  request.start = whole('own-start', 'start') ?? 0;
  const length = whole('own-length', 'length');
  if (length !== undefined) request.length = length;
  request.prefilterOrder = whole('own-order', 'prefilterOrder') ?? 1;
  const h = byId('own-h').value.trim();
  if (h !== '') {
    const v = Number(h);
    if (!Number.isFinite(v)) throw new Error(`samplingPeriod must be a number of seconds (got "${h.slice(0, 40)}")`);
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
      if (!Number.isFinite(v)) throw new Error(`noiseStd[${i}] must be a number, or ? to estimate it (got "${x.slice(0, 40)}")`);
      return v;
    });
  }
  return request;
}

/** Schedules an identification on the next animation frame (repeated calls coalesce). */
function scheduleIdentify() {
  if (own.pending) return;
  own.pending = true;
  requestAnimationFrame(() => {
    own.pending = false;
    identify().catch((e) => setError(`internal error (please report): ${e?.message ?? e}`));
  });
}

/** Runs every estimator for the settings; on success renders, on an error keeps the screen. */
async function identify() {
  if (!own.dataset) return;
  let request;
  let result;
  const t0 = performance.now();
  try {
    request = await guarded('reading the settings', readRequest);
    result = await guarded('identifying', () => {
      if (own.trapNext) {
        own.trapNext = false;
        own.mod.trapForTesting();
      }
      return own.dataset.identify(request);
    });
  } catch (e) {
    const message = e?.message ?? String(e);
    markInvalid(message);
    setError(`Not updated: ${message}.${own.result ? ' The result shown is from the last valid setting.' : ''}`);
    return;
  }
  own.ms = performance.now() - t0;
  markInvalid('');
  setError('');
  if (own.resultDataset && own.resultDataset !== own.dataset) own.resultDataset.free();
  own.resultDataset = own.dataset;
  own.result = result;
  own.request = request;
  render();
}

/** Draws the figures (when visible) and fills the tables of the result on screen. */
function render() {
  const r = own.result;
  if (!r) return;
  for (const id of ['card-own-result', 'card-own-poles', 'card-own-residuals', 'card-own-diagnostics', 'card-own-estimators']) byId(id).hidden = false;
  fillResidualStates(r);
  drawFigures();
  renderSummary(r);
  renderDiagnostics(r);
  renderEstimators(r);
  own.renderCount += 1;
}

/** The residual-state select, kept when the states are the same. */
function fillResidualStates(r) {
  const select = byId('own-residual-state');
  const names = r.data.states;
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

/** Draws the pole map and residual plot (skipped while the tab is hidden). */
function drawFigures() {
  const ds = own.resultDataset;
  if (!own.result || !ds) return;
  const poles = byId('own-fig-poles');
  const residuals = byId('own-fig-residuals');
  try {
    if (poles.clientWidth > 0) {
      const dpr = sizeCanvas(poles);
      ds.drawPoleMap(poles, byId('own-pole-zoom').checked, dpr);
    }
    if (residuals.clientWidth > 0) {
      const dpr = sizeCanvas(residuals);
      ds.drawResiduals(residuals, Number(byId('own-residual-state').value || 0), dpr);
    }
  } catch (e) {
    if (isTrap(e)) recover('drawing').catch(() => {});
    else setError(`internal error (please report): ${e?.message ?? e}`);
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
  const text = `${d.name}: rows ${d.start} … ${d.start + d.length} (N = ${d.length}) of ${d.rows}; states ${d.states.join(', ')}; inputs ${d.inputs.join(', ')}; `
    + `h = ${fmt(d.samplingPeriod)} s (${d.samplingPeriodSource}); target ${r.target.kind}; σ = ${noise}${estimated}. `
    + `eig(Â + B̂F) = ${r.closedLoopPoles.map((p) => fmtComplex(p)).join(', ')}; every estimator in ${own.ms.toFixed(0)} ms.`;
  byId('own-summary').textContent = text;
  setChildren(byId('own-matrices'), [matrixElement('F', r.f), matrixElement('T', r.t), matrixElement('Â', r.a), matrixElement('B̂', r.b)]);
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

/** Exports a figure of the tab as PNG or SVG. */
function exportFigure(kind, canvasId) {
  const canvas = byId(canvasId);
  if (!own.result || !canvas) return;
  const stem = canvasId === 'own-fig-poles' ? 'ddpp-own-poles' : `ddpp-own-residuals-${own.result.data.states[Number(byId('own-residual-state').value || 0)] ?? 'x'}`;
  if (kind === 'png') {
    canvas.toBlob((blob) => { if (blob) download(blob, `${stem}.png`); }, 'image/png');
    return;
  }
  const ds = own.resultDataset;
  const svg = canvasId === 'own-fig-poles'
    ? ds.svg('poles', 0, Math.round(canvas.clientWidth), Math.round(canvas.clientHeight), byId('own-pole-zoom').checked)
    : ds.svg('residuals', Number(byId('own-residual-state').value || 0), Math.round(canvas.clientWidth), Math.round(canvas.clientHeight), false);
  download(new Blob([svg], { type: 'image/svg+xml' }), `${stem.replace(/[^A-Za-z0-9_.-]/g, '_')}.svg`);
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

/** Exposes hooks for the browser tests. */
function exposeHooks() {
  window.ddppOwnData = Object.freeze({
    get result() { return own.result; },
    get renderCount() { return own.renderCount; },
    get summary() { return own.summary; },
    get instances() { return own.instances; },
    get errorText() { return byId('own-error').textContent; },
    /** Makes the next identification trap the module (a deliberate Rust panic), to test the recovery. */
    trapOnNextIdentify() { own.trapNext = true; },
    /** Time (ms) of the last identification (every estimator). */
    get lastMs() { return own.ms; },
  });
}

/** Starts the tab: loads the module's exports and wires the controls. */
export async function startOwnData() {
  const panel = byId('panel-owndata');
  if (!panel) return;
  await loadModule(false);
  byId('own-file').addEventListener('change', (e) => {
    loadFile(e.target.files?.[0]).catch((err) => setFileStatus(`Not loaded: ${err?.message ?? err}.`, 'error'));
    e.target.value = '';
  });
  byId('own-load-sample').addEventListener('click', () => { loadSample().catch((err) => setFileStatus(`Not loaded: ${err?.message ?? err}.`, 'error')); });
  attachDrop(byId('own-drop'));
  byId('card-own-settings').addEventListener('input', (e) => { if (!e.target.closest('#own-roles')) scheduleIdentify(); });
  byId('card-own-settings').addEventListener('change', (e) => { if (e.target.tagName === 'SELECT' && !e.target.closest('#own-roles')) scheduleIdentify(); });
  byId('own-delimiter').addEventListener('change', () => { if (own.source) loadText(own.source.text, own.source.name); });
  byId('own-pole-zoom').addEventListener('change', drawFigures);
  byId('own-residual-state').addEventListener('change', drawFigures);
  byId('own-export-json').addEventListener('click', () => {
    if (own.result) download(new Blob([own.resultDataset.resultJson()], { type: 'application/json' }), 'ddpp-own-result.json');
  });
  panel.addEventListener('click', (e) => {
    const b = e.target.closest?.('button[data-own-export]');
    if (b) exportFigure(b.dataset.ownExport, b.dataset.canvas);
  });
  if (typeof ResizeObserver === 'function') new ResizeObserver(() => drawFigures()).observe(panel);
  exposeHooks();
}
