// The studies tab: a Monte Carlo over seeds and the sweeps of the prefilter order and the noise
// level, of the setting on screen. The seeds run in the worker pool (studies.js: one module
// instance per worker); the main thread's module merges them into a MonteCarlo or Sweep
// accumulator, which also draws the figures (src/figures, through plotters-canvas). A study's
// results stay on screen until the next study has some of its own: a bad field, a cancel or a
// failure never blanks them.

import { StudyRunner } from './studies.js';
import { studyLimits } from './protocol.js';
import { monteCarloReading, sweepReading, sweepSettingWords, monteCarloSettingWords, settingOf, bestWords, sweepCsv } from './studyreading.js';
import { schema } from './schema.js';
import { sizeCanvas, drawn, drawMessage } from './figures.js';
import { download, exportPng } from './exports.js';
import { isTrap } from './engine.js';
import { el } from './tables.js';
import { fmt } from './format.js';
import { byId, say, fieldError, drawIfChanged } from './ui.js';

/** The symbol of study metric `k` as the module indexes them (δλ(Ad), ΔA, ΔB, δλ(A), ΔG: schema().metrics). */
function metricSymbol(k) {
  return schema().metrics[k]?.symbol ?? '';
}

/** A whole number in [lo, hi] from an input's text, or an error message naming `name`. */
export function readWhole(text, name, lo, hi) {
  const t = String(text).trim();
  const v = Number(t);
  if (t === '' || !Number.isInteger(v) || v < lo || v > hi) return { error: `${name} must be a whole number from ${lo} to ${hi.toLocaleString('en-US').replace(/,/g, ' ')} (got "${t.slice(0, 40)}")` };
  return { value: v };
}

/** A positive finite number from an input's text, or an error message naming `name`. */
export function readPositive(text, name, hi = Infinity) {
  const t = String(text).trim();
  const v = Number(t);
  if (t === '' || !Number.isFinite(v) || v <= 0 || v > hi) return { error: `${name} must be a number above 0${Number.isFinite(hi) ? ` and at most ${hi}` : ''} (got "${t.slice(0, 40)}")` };
  return { value: v };
}

/** "0.84 s", "120 ms". */
function duration(ms) {
  return ms >= 1000 ? `${(ms / 1000).toFixed(2)} s` : `${Math.round(ms)} ms`;
}

// The tab's state: plain module variables, set once by attachStudies() (the page has one studies
// tab); every function below reads them.
/** The page's side of the tab: {api(), lab(), config(), guarded(fn), onTrap(error, during), setPrefilterOrder(m), visible()}. */
let host = null;
/** The StudyRunner (studies.js) the seeds run on. */
let runner = null;
/** Each study's accumulator and what it shows: {montecarlo, sweep}, as attachStudies creates them. */
let studies = null;

/** Replaces a study's accumulator (the old one is freed unless its module instance is gone). */
function adopt(study, acc) {
  if (study.acc && study.acc !== acc && study.generation === host.api().generation) {
    try {
      study.acc.free();
    } catch {
      // already freed or its instance trapped
    }
  }
  study.acc = acc;
  study.generation = host.api().generation;
}

/** Whether a study's accumulator may be used now (same module instance as the page's lab). */
function usable(study) {
  return study.acc !== null && study.generation === host.api().generation;
}

function sameConfig(a, b) {
  return a !== null && b !== null && JSON.stringify(a) === JSON.stringify(b);
}

// ---- Monte Carlo ----

function readMonteCarlo() {
  const seeds = readWhole(byId('mc-seeds').value, 'Seeds K', 1, studyLimits().maxSeeds);
  fieldError('mc-seeds', seeds.error);
  return seeds.error ? null : { seeds: seeds.value, vary: byId('mc-vary').value };
}

function runMonteCarlo() {
  const status = byId('mc-status');
  if (host.restarting()) {
    say(status, 'Not started: the computation engine is restarting; try again in a moment.', 'error');
    return;
  }
  const opts = readMonteCarlo();
  if (!opts) {
    say(status, `Not started: ${byId('mc-seeds-error').textContent}.${studies.montecarlo.summary ? ' The results shown are of the last study.' : ''}`, 'error');
    return;
  }
  const config = host.config();
  if (!config) {
    say(status, 'Not started: there is no valid setting on screen yet.', 'error');
    return;
  }
  const study = studies.montecarlo;
  setRunning('mc', true);
  const started = { config, seeds: opts.seeds, vary: opts.vary };
  say(status, `Monte Carlo started: ${monteCarloSettingWords(started)}.`);
  runner.runMonteCarlo({ config, seeds: opts.seeds, vary: opts.vary }, {
    keepAccumulator: true,
    onProgress: (p) => progress('mc', p, runner),
    onSummary: host.guarded((summary, info) => {
      takeSummary(study, summary, info, started);
      drawMonteCarlo(true);
      refresh();
    }),
    onEnd: host.guarded((outcome) => {
      setRunning('mc', false);
      study.outcome = outcome;
      finish(study, outcome, () => drawMonteCarlo(true));
      say(status, endWords('Monte Carlo', outcome, started.seeds), outcome.status === 'failed' ? 'error' : 'info');
      progress('mc', { done: outcome.done, total: outcome.total }, runner, outcome.status);
      if (outcome.error?.trap && outcome.error.where !== 'worker') host.onTrap(new WebAssembly.RuntimeError(outcome.error.message), 'running the Monte Carlo study');
      refresh();
    }),
  });
}

/** Writes `text` on the canvases of a study that has nothing to show (yet, or any more). */
function placeholders(ids, text, force) {
  for (const id of ids) {
    const canvas = byId(id);
    if (canvas) drawStudyCanvas(canvas, `placeholder|${text}`, force, () => {
      drawMessage(canvas, text);
      return { layout: null, kind: 'placeholder', index: '' };
    });
  }
}

function drawMonteCarlo(force) {
  const study = studies.montecarlo;
  if (!host.visible()) return;
  if (!usable(study)) {
    if (!study.summary) placeholders(['fig-mc-dist-sub1', 'fig-mc-dist-sub2', 'fig-mc-cloud-sub1', 'fig-mc-cloud-sub2'], 'press “Run Monte Carlo” to fill this', force);
    return;
  }
  const k = Number(byId('mc-metric').value) || 0;
  const zoom = byId('mc-zoom').checked;
  const lab = host.lab();
  renderMcTable(study, k);
  renderMcReading(study, k);
  renderMcNotes(study);
  for (const s of [0, 1]) {
    const dist = byId(`fig-mc-dist-sub${s + 1}`);
    drawStudyCanvas(dist, `${study.version}|${k}`, force, (dpr) => ({ layout: study.acc.drawDistribution(dist, s, k, lab, dpr), kind: 'montecarlo-', index: s + 1 }));
    const cloud = byId(`fig-mc-cloud-sub${s + 1}`);
    drawStudyCanvas(cloud, `${study.version}|${zoom}`, force, (dpr) => ({ layout: study.acc.drawCloud(cloud, s, zoom, dpr), kind: 'montecarlo-poles-', index: s + 1 }));
  }
}

/** The study's notes in words: seeds whose gain is unstable, and printed values of Table 2 outside the seeds' distribution. */
function renderMcNotes(study) {
  const box = byId('mc-notes');
  const list = byId('mc-note-list');
  const key = `${study.version}`;
  if (!box || !list || list.dataset.key === key || !study.summary) return;
  list.dataset.key = key;
  const stability = Array.isArray(study.summary.stabilityNotes) ? study.summary.stabilityNotes : [];
  const paper = Array.isArray(study.summary.paperNotes) ? study.summary.paperNotes : [];
  const items = [
    ...stability.map((t) => el('li', { cls: 'warning', text: `⚠ ${t}` })),
    ...paper.map((n) => el('li', { cls: n.position === 'belowAll' || n.position === 'aboveAll' ? 'warning' : 'note', text: String(n.text) })),
  ];
  list.replaceChildren(...items);
  box.hidden = items.length === 0;
}

/** The Monte Carlo in plain words, from its numbers (studyreading.js), for the metric shown. */
function renderMcReading(study, k) {
  const list = byId('mc-reading');
  const key = `${study.version}|${k}`;
  if (!list || list.dataset.key === key || !study.summary) return;
  list.dataset.key = key;
  list.replaceChildren(...monteCarloReading(study.summary, k).map((r) => {
    const li = el('li', { text: r.text });
    li.dataset.sub = String(r.sub + 1);
    return li;
  }));
  const setting = byId('mc-setting');
  if (setting && study.started) setting.textContent = `Ran at: ${monteCarloSettingWords({ ...study.started, seeds: study.summary.seeds })}.`;
  byId('mc-reading-box').hidden = list.children.length === 0;
}

/** The numbers behind the distributions, as a table (the figures' text alternative). */
function renderMcTable(study, k) {
  const table = byId('mc-table');
  const key = `${study.version}|${k}`;
  if (!table || table.dataset.key === key || !study.summary) return;
  table.dataset.key = key;
  const cell = (sub) => {
    const q = sub?.metrics?.[k];
    const failed = `${sub?.failures ? ` (${sub.failures} failed)` : ''}${sub?.unstable ? ` (${sub.unstable} unstable)` : ''}`;
    return el('td', { text: q ? `${fmt(q.median)} [${fmt(q.p10)}, ${fmt(q.p90)}]${failed}` : `–${failed}` });
  };
  const name = metricSymbol(k);
  table.replaceChildren(
    el('caption', { text: `${name} per solve: median [10 %, 90 %] over ${study.summary.seeds} seeds` }),
    el('thead', {}, [el('tr', {}, [el('th', { text: 'solve', attrs: { scope: 'col' } }), el('th', { text: 'subsystem 1', attrs: { scope: 'col' } }), el('th', { text: 'subsystem 2', attrs: { scope: 'col' } })])]),
    el('tbody', {}, study.summary.solves.map((sv) => el('tr', {}, [el('th', { text: sv.label, attrs: { scope: 'row' } }), cell(sv.subsystems?.[0]), cell(sv.subsystems?.[1])]))),
  );
}

// ---- sweeps ----

function syncSweepAxis() {
  const noise = byId('sweep-axis').value === 'noiseScale';
  byId('sweep-steps-field').hidden = !noise;
  byId('sweep-from-label').textContent = noise ? 'From factor' : 'From M';
  byId('sweep-to-label').textContent = noise ? 'To factor' : 'To M';
  const from = byId('sweep-from');
  const to = byId('sweep-to');
  if (from.dataset.axis !== byId('sweep-axis').value) {
    from.value = noise ? '0.1' : '1';
    to.value = noise ? '10' : '50';
    from.dataset.axis = byId('sweep-axis').value;
  }
  for (const id of ['sweep-from', 'sweep-to', 'sweep-steps']) fieldError(id, null);
}

/**
 * A prefilter order read by readWhole, checked against the setting as the module checks it
 * (M ≤ the window length, by validateConfig): `read` unchanged, or an error naming `name`.
 */
function orderOf(config, read, name) {
  if (read.error) return read;
  try {
    host.api().validateConfig({ ...config, solver: { ...config.solver, prefilter: { ...config.solver.prefilter, order: read.value } } });
  } catch (e) {
    if (isTrap(e)) throw e;
    if (e?.field === 'solver.prefilter.order') return { error: `${name} ${String(e.message).replace(/^solver\.prefilter\.order /, '')}` };
  }
  return read;
}

function readSweep(config) {
  const axis = byId('sweep-axis').value === 'noiseScale' ? 'noiseScale' : 'prefilterOrder';
  const errors = [];
  const { maxSeeds, maxValues, maxNoiseSteps } = studyLimits();
  const seeds = readWhole(byId('sweep-seeds').value, 'Seeds per point', 1, maxSeeds);
  fieldError('sweep-seeds', seeds.error);
  if (seeds.error) errors.push(seeds.error);
  let values = null;
  if (axis === 'prefilterOrder') {
    const from = orderOf(config, readWhole(byId('sweep-from').value, 'From M', 1, maxValues), 'From M');
    const to = orderOf(config, readWhole(byId('sweep-to').value, 'To M', 1, maxValues), 'To M');
    fieldError('sweep-from', from.error);
    fieldError('sweep-to', to.error ?? (!from.error && to.value < from.value ? `To M must be at least From M (${from.value}; got ${to.value})` : null));
    if (from.error || to.error) errors.push(from.error ?? to.error);
    else if (to.value < from.value) errors.push(byId('sweep-to-error').textContent);
    else values = Array.from({ length: to.value - from.value + 1 }, (_, i) => from.value + i);
  } else {
    const low = readPositive(byId('sweep-from').value, 'From factor', 1000);
    const high = readPositive(byId('sweep-to').value, 'To factor', 1000);
    const steps = readWhole(byId('sweep-steps').value, 'Steps', 2, maxNoiseSteps);
    fieldError('sweep-from', low.error);
    fieldError('sweep-to', high.error ?? (!low.error && high.value <= low.value ? `To factor must be above From factor (${low.value}; got ${high.value})` : null));
    fieldError('sweep-steps', steps.error);
    const bad = low.error ?? high.error ?? steps.error ?? (high.value <= low.value ? byId('sweep-to-error').textContent : null);
    if (bad) errors.push(bad);
    else {
      try {
        values = Array.from(host.api().noiseValues(low.value, high.value, steps.value));
      } catch (e) {
        if (isTrap(e)) throw e;
        errors.push(e?.message ?? String(e));
      }
    }
  }
  const { maxSweepRuns } = studyLimits();
  if (!errors.length && values && values.length * seeds.value > maxSweepRuns) {
    const message = `Seeds per point × values must be at most ${maxSweepRuns.toLocaleString('en-US').replace(/,/g, ' ')} runs (got ${values.length} × ${seeds.value})`;
    fieldError('sweep-seeds', message);
    errors.push(message);
  }
  return errors.length ? { error: errors[0] } : { axis, values, seeds: seeds.value };
}

function runSweep() {
  const status = byId('sweep-status');
  if (host.restarting()) {
    say(status, 'Not started: the computation engine is restarting; try again in a moment.', 'error');
    return;
  }
  const config = host.config();
  if (!config) {
    say(status, 'Not started: there is no valid setting on screen yet.', 'error');
    return;
  }
  const opts = readSweep(config);
  if (opts.error) {
    say(status, `Not started: ${opts.error}.${studies.sweep.summary ? ' The results shown are of the last sweep.' : ''}`, 'error');
    return;
  }
  const study = studies.sweep;
  setRunning('sweep', true);
  const started = { config, ...opts };
  say(status, `Sweep started: ${sweepSettingWords(started)}.`);
  runner.runSweep({ config, axis: opts.axis, values: opts.values, seeds: opts.seeds }, {
    keepAccumulator: true,
    onProgress: (p) => progress('sweep', p, runner),
    onSummary: host.guarded((summary, info) => {
      takeSummary(study, summary, info, started);
      showBest(summary);
      drawSweep(true);
      refresh();
    }),
    onEnd: host.guarded((outcome) => {
      setRunning('sweep', false);
      study.outcome = outcome;
      finish(study, outcome, () => {
        showBest(study.summary);
        drawSweep(true);
      });
      say(status, `${endWords('Sweep', outcome, started.seeds)} Setting: ${sweepSettingWords(started)}.`, outcome.status === 'failed' ? 'error' : 'info');
      progress('sweep', { done: outcome.done, total: outcome.total }, runner, outcome.status);
      if (outcome.error?.trap && outcome.error.where !== 'worker') host.onTrap(new WebAssembly.RuntimeError(outcome.error.message), 'running the sweep');
      refresh();
    }),
  });
}

function showBest(summary) {
  const row = byId('sweep-best-row');
  const best = summary?.best;
  if (best === undefined || best === null) {
    row.hidden = true;
    return;
  }
  const order = summary.axis === 'prefilterOrder';
  byId('sweep-best').textContent = bestWords(summary);
  const use = byId('sweep-use-best');
  use.hidden = !order;
  use.textContent = `Use M = ${Math.round(best)}`;
  use.dataset.order = String(Math.round(best));
  row.hidden = false;
}

function drawSweep(force) {
  const study = studies.sweep;
  if (!host.visible()) return;
  if (!usable(study)) {
    if (!study.summary) placeholders(schema().studies.sweepMetrics.flatMap((k) => [1, 2].map((s) => `fig-sweep-${k}-sub${s}`)), 'press “Run sweep” to fill this', force);
    return;
  }
  renderSweepTable(study);
  renderSweepReading(study);
  for (const k of schema().studies.sweepMetrics) {
    for (const s of [0, 1]) {
      const canvas = byId(`fig-sweep-${k}-sub${s + 1}`);
      drawStudyCanvas(canvas, `${study.version}`, force, (dpr) => ({ layout: study.acc.draw(canvas, s, k, dpr), kind: `sweep-${metricSymbol(k)}-`, index: s + 1 }));
    }
  }
}

/** The sweep in plain words, from its numbers (studyreading.js), and the setting it ran at under its heading. */
function renderSweepReading(study) {
  const list = byId('sweep-reading');
  const key = `${study.version}`;
  if (!list || list.dataset.key === key || !study.summary || !study.started) return;
  list.dataset.key = key;
  list.replaceChildren(...sweepReading(study.summary, settingOf(study.started.config)).map((t) => el('li', { text: t })));
  byId('sweep-reading-box').hidden = list.children.length === 0;
  byId('sweep-setting').textContent = `Ran at: ${sweepSettingWords({ ...study.started, seeds: study.summary.seeds })}.`;
}

/** The sweep's exports: its summary (the CLI's sweep --json shape) with the setting it ran at, or its quantiles as CSV with the setting in comment lines. */
function exportSweep(kind) {
  const study = studies.sweep;
  if (!study.summary || !study.started) return;
  const words = sweepSettingWords({ ...study.started, seeds: study.summary.seeds });
  const name = study.summary.axis === 'noiseScale' ? 'sweep-noise' : 'sweep-prefilter';
  if (kind === 'csv') download(new Blob([sweepCsv(study.summary, words)], { type: 'text/csv' }), `ddpp-${name}.csv`);
  else download(new Blob([JSON.stringify({ setting: { words, ...settingOf(study.started.config), axis: study.started.axis, values: study.started.values, seedsPerPoint: study.summary.seeds, config: study.started.config }, ...study.summary }, null, 1)], { type: 'application/json' }), `ddpp-${name}.json`);
}

/** The medians behind the sweep's δλ(Ad) curves, one row per value (the figures' text alternative). */
function renderSweepTable(study) {
  const table = byId('sweep-table');
  const summary = study.summary;
  const key = `${study.version}`;
  if (!table || table.dataset.key === key || !summary || !Array.isArray(summary.points)) return;
  table.dataset.key = key;
  const byM = summary.axis === 'prefilterOrder';
  const labels = summary.points[0]?.curves?.map((c) => String(c.label)) ?? [];
  const median = (curve, s) => curve?.subsystems?.[s]?.metrics?.[0]?.median;
  const value = (p) => {
    const v = byM ? `M = ${p.value}` : `${fmt(p.value)}×`;
    const marks = [byM && p.value === summary.best ? 'best' : null, p.value === summary.current ? 'current' : null].filter(Boolean);
    return marks.length ? `${v} (${marks.join(', ')})` : v;
  };
  const cell = (curve) => {
    const [a, b] = [median(curve, 0), median(curve, 1)];
    return el('td', { text: `${typeof a === 'number' ? fmt(a) : '–'} · ${typeof b === 'number' ? fmt(b) : '–'}` });
  };
  table.replaceChildren(
    el('caption', { text: `δλ(Ad), median over ${summary.seeds} seeds at each ${byM ? `prefilter order, at noise × ${settingOf(study.started?.config).noiseScale}` : 'noise factor'}: subsystem 1 · subsystem 2` }),
    el('thead', {}, [el('tr', {}, [el('th', { text: byM ? 'prefilter order' : 'noise factor', attrs: { scope: 'col' } }), ...labels.map((l) => el('th', { text: l, attrs: { scope: 'col' } }))])]),
    el('tbody', {}, summary.points.map((p) => el('tr', {}, [el('th', { text: value(p), attrs: { scope: 'row' } }), ...labels.map((l) => cell(p.curves?.find((c) => c.label === l)))]))),
  );
}

// ---- shared ----

/** Draws a canvas unless it already shows `key` at its size, or is hidden. */
function drawStudyCanvas(canvas, key, force, draw) {
  drawIfChanged(canvas, key, force, () => {
    const dpr = sizeCanvas(canvas);
    const d = draw(dpr);
    if (d.layout) drawn.set(canvas, { ...d, dpr });
    else drawn.delete(canvas);
  });
}

/** Takes a partial or final summary of a running study, with the accumulator it draws from. */
function takeSummary(study, summary, info, started) {
  adopt(study, info.accumulator);
  study.summary = summary;
  study.config = started.config;
  study.started = started;
  study.version += 1;
}

/** Takes a study's outcome: its last summary (every merged seed) and the accumulator it kept, or none after the page's module trapped. */
function finish(study, outcome, redraw) {
  if (outcome.error?.trap && outcome.error.where !== 'worker') {
    study.acc = null; // freed by the runner; the instance is being replaced
    study.generation = 0;
    return;
  }
  if (outcome.accumulator && outcome.summary) {
    adopt(study, outcome.accumulator);
    study.summary = outcome.summary;
    study.version += 1;
    redraw();
  }
}

/** One study at a time (starting one would cancel the other): both Run buttons wait; focus follows the enabled button. */
function setRunning(prefix, running) {
  const run = byId(`${prefix}-run`);
  const cancel = byId(`${prefix}-cancel`);
  const focused = document.activeElement;
  for (const id of ['mc-run', 'sweep-run']) byId(id).disabled = running;
  cancel.disabled = !running;
  if (running && focused === run) cancel.focus();
  else if (!running && focused === cancel) run.focus();
  syncExports();
}

/** Export buttons work only when there is a figure to export. */
function syncExports() {
  const mc = usable(studies.montecarlo);
  const sw = usable(studies.sweep);
  for (const b of document.querySelectorAll('#card-montecarlo button[data-study-export]')) b.disabled = !mc;
  for (const b of document.querySelectorAll('#card-sweep button[data-study-export]')) b.disabled = !sw;
  byId('mc-json').disabled = !studies.montecarlo.summary;
  for (const id of ['sweep-csv', 'sweep-json']) byId(id).disabled = !studies.sweep.summary;
}

function progress(prefix, p, r, ended) {
  const bar = byId(`${prefix}-progress`);
  const total = Math.max(1, p.total ?? 1);
  bar.max = total;
  bar.value = Math.min(total, p.done ?? 0);
  const mode = r.mode === 'main-thread' || (!ended && r.workerCount === 0) ? 'on the page (no workers)' : `${r.workerCount || r.size} worker${(r.workerCount || r.size) === 1 ? '' : 's'}`;
  const text = ended ? '' : `${p.done ?? 0} of ${p.total} seeds · ${mode}`;
  byId(`${prefix}-progress-text`).textContent = text;
}

function endWords(what, outcome, seeds) {
  const t = duration(outcome.elapsedMs ?? 0);
  const shown = outcome.summary?.seeds ?? 0;
  if (outcome.status === 'done') return `${what} done: ${shown} seeds in ${t}${outcome.mode === 'main-thread' ? ' (on the page: this browser gave no workers)' : ''}.`;
  if (outcome.status === 'cancelled') return shown > 0 ? `${what} cancelled after ${shown} of ${seeds} seeds; the results shown are of those seeds.` : `${what} cancelled before any seed finished.`;
  const kept = outcome.summary ? ` The results shown are of the ${shown} seeds that finished.` : '';
  return `${what} failed: ${String(outcome.error?.message ?? 'unknown error').replace(/\.\s*$/, '')}.${kept}`;
}

/** Says when a study's results are for another setting than the one on screen. */
function refresh() {
  const config = host.config();
  for (const [name, study] of Object.entries(studies)) {
    const status = byId(name === 'montecarlo' ? 'mc-status' : 'sweep-status');
    // Figures and tables of an earlier setting are dimmed (the status line says why).
    const earlier = Boolean(study.summary) && !sameConfig(study.config, config);
    for (const e of byId(name === 'montecarlo' ? 'card-montecarlo' : 'card-sweep').querySelectorAll('.plots, .scroll, .study-reading')) {
      if (e.classList.contains('stale') !== earlier) e.classList.toggle('stale', earlier);
    }
    if (!study.summary || runner.busy) continue;
    const stale = earlier;
    if (stale && status.dataset.kind !== 'error') say(status, `These results are for an earlier setting: run the ${name === 'montecarlo' ? 'Monte Carlo' : 'sweep'} again to update them.`, 'stale');
    else if (!stale && status.dataset.kind === 'stale') say(status, `These results are for the setting on screen.`, 'info');
  }
}

function exportStudy(button) {
  const canvas = byId(button.dataset.canvas);
  if (!canvas || !/^fig-(mc|sweep)-/.test(canvas.id)) return; // the plant tab's own buttons are plant.js's
  if (button.dataset.studyExport === 'png') {
    if (drawn.get(canvas)) exportPng(canvas);
    return;
  }
  const id = canvas.id;
  let svg = null;
  let name = '';
  if (id.startsWith('fig-mc-') && usable(studies.montecarlo)) {
    name = id.startsWith('fig-mc-cloud') ? 'montecarlo-poles.svg' : 'montecarlo.svg';
    svg = studies.montecarlo.acc.svg(name, host.lab());
  } else if (id.startsWith('fig-sweep-') && usable(studies.sweep)) {
    name = studies.sweep.summary?.axis === 'noiseScale' ? 'sweep-noise.svg' : 'sweep-prefilter.svg';
    svg = studies.sweep.acc.svg();
  }
  if (svg) download(new Blob([svg], { type: 'image/svg+xml' }), `ddpp-${name}`);
}

/**
 * Wires the studies tab. `host`: {api(), lab(), config() (the setting on screen), guarded(fn),
 * onTrap(error, during), setPrefilterOrder(m), visible() (the tab is shown)}. Returns
 * {draw(force), refresh(), reset(api), runner, state}.
 */
export function attachStudies(hostArg) {
  host = hostArg;
  const limits = studyLimits();
  for (const id of ['mc-seeds', 'sweep-seeds']) byId(id).max = String(limits.maxSeeds);
  byId('sweep-steps').max = String(limits.maxNoiseSteps);
  runner = new StudyRunner(host.api());
  studies = {
    montecarlo: { acc: null, summary: null, config: null, generation: 0, version: 0, outcome: null },
    sweep: { acc: null, summary: null, config: null, generation: 0, version: 0, outcome: null, axis: null },
  };

  byId('mc-run').addEventListener('click', host.guarded(runMonteCarlo));
  byId('sweep-run').addEventListener('click', host.guarded(runSweep));
  for (const id of ['mc-cancel', 'sweep-cancel']) byId(id).addEventListener('click', host.guarded(() => runner.cancel()));
  byId('mc-metric').addEventListener('change', host.guarded(() => drawMonteCarlo(false)));
  byId('mc-zoom').addEventListener('change', host.guarded(() => drawMonteCarlo(false)));
  byId('mc-seeds').addEventListener('input', () => fieldError('mc-seeds', null));
  byId('sweep-axis').addEventListener('change', host.guarded(syncSweepAxis));
  for (const id of ['sweep-from', 'sweep-to', 'sweep-steps', 'sweep-seeds']) byId(id).addEventListener('input', () => fieldError(id, null));
  byId('sweep-use-best').addEventListener('click', host.guarded(() => host.setPrefilterOrder(Number(byId('sweep-use-best').dataset.order))));
  byId('mc-json').addEventListener('click', host.guarded(() => {
    if (studies.montecarlo.summary) download(new Blob([JSON.stringify(studies.montecarlo.summary, null, 1)], { type: 'application/json' }), 'ddpp-montecarlo.json');
  }));
  byId('sweep-csv').addEventListener('click', host.guarded(() => exportSweep('csv')));
  byId('sweep-json').addEventListener('click', host.guarded(() => exportSweep('json')));
  document.addEventListener('click', host.guarded((e) => {
    const b = e.target.closest?.('button[data-study-export]');
    if (b) exportStudy(b);
  }));
  syncSweepAxis();
  syncExports();
  // Workers load their module while the user reads the tab, not when Run is pressed.
  const warm = () => runner.prepare().catch(() => {});
  if (typeof requestIdleCallback === 'function') requestIdleCallback(warm, { timeout: 3000 });
  else setTimeout(warm, 1500);

  return {
    runner,
    studies,
    /** Redraws the studies' figures (only those whose data or size changed, unless `force`). */
    draw(force = false) {
      try {
        drawMonteCarlo(force);
        drawSweep(force);
      } catch (e) {
        if (isTrap(e)) host.onTrap(e, 'drawing the studies');
        else throw e;
      }
    },
    refresh,
    /** After the page's module instance was replaced: the studies' accumulators are gone with the old one. */
    reset(api) {
      runner.cancel();
      runner.setApi(api);
      for (const study of Object.values(studies)) {
        study.acc = null;
        study.generation = 0;
      }
      syncExports();
      for (const id of ['mc-status', 'sweep-status']) {
        if (studies[id === 'mc-status' ? 'montecarlo' : 'sweep'].summary) say(byId(id), 'The computation engine restarted: the figures above stay as they were; run the study again to redraw them.', 'stale');
      }
    },
  };
}
