// The "On the robot" tab: every gain of the result on screen applied to the nonlinear robot
// (eq. 50 from a tilt, no excitation), a verdict per gain and the θb responses, and the
// animation of the robot from the experiment or from any of those runs. The gains are simulated
// in a Web Worker (plantrunner.js; on the page, between animation frames, without one), with
// progress and a Cancel button; the page's Lab takes the finished trajectories
// (Lab.adoptValidation, which refuses any that are not of the result on screen) and draws them.
// Until then the verdicts on screen stay, marked as of an earlier setting. This file reads the
// three settings, fills the table and runs the clock.

import { el } from './tables.js';
import { sizeCanvas, drawn } from './figures.js';
import { download, exportPng } from './exports.js';
import { isTrap } from './engine.js';
import { ValidationRunner } from './plantrunner.js';
import { schema } from './schema.js';
import { byId, say, fieldError, drawIfChanged } from './ui.js';

/** The validation settings' controls: input id, key of ValidationSettings, label. Their ranges and units are the module's (schema().validation). */
export const PLANT_FIELDS = [
  { id: 'plant-tilt', key: 'tiltDeg', label: 'Initial body tilt' },
  { id: 'plant-horizon', key: 'horizon', label: 'Horizon' },
  { id: 'plant-bound', key: 'boundDeg', label: 'Fall bound' },
];

/** The module's range of setting `key`: {lo, hi, unit}. */
function rangeOf(key) {
  const r = schema().validation.find((x) => x.key === key);
  if (!r) throw new Error(`internal error (please report): the module has no range for validation.${key}`);
  return r;
}

/** Playback speeds the speed control offers. */
const SPEEDS = new Set([0.25, 0.5, 1, 2, 4]);
/** A validation still running after this many ms is said in the status line (a quick one is not, so a screen reader is not told twice on every change). */
export const SLOW_VALIDATION_MS = 600;

/** Reads the three settings; {settings} or {errors: [{id, message}]}. Rust checks the rest (tilt ≠ 0, bound above the tilt). */
export function readPlantSettings(values) {
  const settings = {};
  const errors = [];
  for (const f of PLANT_FIELDS) {
    const { lo, hi, unit } = rangeOf(f.key);
    const t = String(values[f.id] ?? '').trim();
    const v = Number(t);
    if (t === '' || !Number.isFinite(v) || v < lo || v > hi) errors.push({ id: f.id, message: `${f.label} must be a number from ${lo} to ${hi}${unit === '°' ? unit : ` ${unit}`} (got "${t.slice(0, 40)}")` });
    else settings[f.key] = v;
  }
  return errors.length ? { errors } : { settings };
}

/** "fell at 2.31 s", "stays up". */
function verdictWords(v) {
  if (v.staysUp) return 'stays up';
  if (typeof v.fallTime === 'number') return `falls at t = ${v.fallTime.toFixed(2)} s`;
  return 'left the simulation';
}

/** What a gain is, for the table. */
function gainWhat(run) {
  if (run.kind === 'model') return 'exact model-based gain (true linear model)';
  if (run.kind === 'initial') return 'initial gain F0 (recorded the data)';
  return 'identified from the data';
}

// The tab's state: plain module variables, set once by attachPlant() (the page has one robot
// tab); every function below reads them.
/** The page's side of the tab: {lab(), result(), config(), guarded(fn), onTrap(e, during), visible()}. */
let host = null;
/** The ValidationRunner (plantrunner.js) the gains run on. */
let runner = null;
/** What the tab shows and runs (its fields are described where attachPlant creates it). */
let state = null;
/** The prefers-reduced-motion query, or null. */
let reduced = null;

/** The settings in the three inputs: {settings} or {errors}. */
function settingsFromInputs() {
  return readPlantSettings(Object.fromEntries(PLANT_FIELDS.map((f) => [f.id, byId(f.id).value])));
}

/** The key of what is on screen: the configuration, the settings and the selected solve. */
function keyOf(settings) {
  return `${JSON.stringify(host.config())}|${JSON.stringify(settings)}|${host.result()?.selected}`;
}

/** Shows a refusal of the settings beside the field its `field` names (validation.<key>) and in the status line. */
function refuse(e) {
  const message = e?.message ?? String(e);
  const f = PLANT_FIELDS.find((x) => e?.field === `validation.${x.key}`);
  if (f) fieldError(f.id, message.replace(`validation.${f.key}`, f.label));
  say(byId('plant-status'), `Not updated: ${f ? message.replace(`validation.${f.key}`, f.label) : message}.${keptWords()}`, 'error');
}

/**
 * Starts a validation if the result or the settings changed since the last one (none runs for
 * them, and the user did not cancel it). The settings are checked here, at once (the plan is
 * cheap); the gains run in the worker. Returns false: nothing new to draw yet.
 */
function validateIfNeeded(again = false) {
  const result = host.result();
  if (!result || !host.visible()) return false;
  for (const f of PLANT_FIELDS) fieldError(f.id, null);
  const read = settingsFromInputs();
  const status = byId('plant-status');
  if (read.errors) {
    for (const e of read.errors) fieldError(e.id, e.message);
    if (state.pending) abandon();
    say(status, `Not updated: ${read.errors[0].message}.${keptWords()}`, 'error');
    return false;
  }
  const key = keyOf(read.settings);
  if (!again && state.key !== '' && key === state.key) {
    // The lab holds the validation of this setting (perhaps one changed and then changed back
    // while a newer validation ran: that one is dropped, and the verdicts shown are current).
    if (state.pending) abandon();
    if (!state.fresh) {
      state.fresh = true;
      say(status, state.verdictText, state.verdictKind);
    }
    showCurrent();
    return false;
  }
  if (!again && state.pending?.key === key) return false;
  if (!again && key === state.cancelledKey) return false;
  let plan;
  try {
    plan = host.lab().validationPlan(read.settings);
  } catch (e) {
    if (isTrap(e)) {
      host.onTrap(e, 'simulating the gains on the robot');
      return false;
    }
    if (state.pending) abandon();
    refuse(e);
    return false;
  }
  start(key, read.settings, plan);
  return false;
}

/** Starts the validation of `settings` for the result on screen (superseding a running one). */
function start(key, settings, plan) {
  if (state.pending) clearTimeout(state.pending.timer);
  state.fresh = false; // until this one is taken, the lab's validation is of other settings (or none)
  state.cancelledKey = '';
  const pending = { key, settings, job: 0, total: plan.total, done: 0, restarted: false, timer: 0, mode: 'worker' };
  state.pending = pending;
  markEarlier();
  setRunning(true);
  showProgress(pending);
  pending.timer = setTimeout(host.guarded(() => {
    if (state.pending !== pending) return;
    say(byId('plant-status'), `Simulating ${pending.total} gains on the nonlinear robot for the setting on screen…${state.validation ? ' The verdicts shown are of an earlier setting.' : ''}`, 'info');
  }), SLOW_VALIDATION_MS);
  const trap = state.trapNext;
  state.trapNext = false;
  runner.start({ config: host.config(), settings, trap }, {
    onProgress: host.guarded((p) => {
      if (state.pending !== pending) return;
      pending.done = p.done;
      pending.total = p.total;
      pending.mode = p.mode;
      showProgress(pending);
    }),
    onRestart: host.guarded(() => {
      if (state.pending !== pending) return;
      pending.restarted = true;
      say(byId('plant-status'), 'The computation engine of the robot tab crashed (an internal error: please report it); restarting it and simulating again…', 'error');
    }),
    onEnd: host.guarded((outcome) => finish(pending, outcome)),
  });
  pending.job = runner.current?.id ?? 0;
}

/** A validation ended: its trajectories are taken if it is still the one wanted. */
function finish(pending, outcome) {
  if (state.pending !== pending) return; // superseded: a newer one is running, or the setting went back
  clearTimeout(pending.timer);
  state.pending = null;
  setRunning(false);
  showProgress(null);
  const status = byId('plant-status');
  if (outcome.status === 'done') {
    if (keyOf(pending.settings) !== pending.key) return; // the result on screen changed meanwhile (invalidate() abandons it: not reached)
    let v;
    try {
      v = host.lab().adoptValidation(outcome.transfer, outcome.states, pending.settings);
    } catch (e) {
      if (isTrap(e)) return void host.onTrap(e, 'taking the simulated gains');
      say(status, `internal error (please report): the simulated gains were refused: ${e?.message ?? e}.${keptWords()}`, 'error');
      return;
    }
    accept(pending, v, outcome);
  } else if (outcome.status === 'cancelled') {
    state.cancelledKey = pending.key;
    say(status, `Cancelled after ${outcome.done} of ${outcome.total || pending.total} gains.${state.validation ? ' The verdicts and responses shown are of an earlier setting of the controls, not the one on screen.' : ''} Press Simulate to run it.`, 'stale');
    markEarlier();
  } else if (outcome.status === 'failed') {
    if (outcome.error?.trap && outcome.error.where === 'page') return void host.onTrap(new WebAssembly.RuntimeError(outcome.error.message), 'simulating the gains on the robot');
    state.cancelledKey = pending.key; // not retried on every redraw; Simulate or a change tries again
    if (outcome.error?.trap) say(status, `${String(outcome.error.message).replace(/\.\s*$/, '')}; it was restarted.${keptWords()}`, 'error');
    else refuse(outcome.error ?? new Error('the simulation failed'));
    markEarlier();
  }
}

/** Takes a validation of the setting on screen: the table, the choices and the figures. */
function accept(pending, v, outcome) {
  state.validation = v;
  state.fresh = true;
  state.key = pending.key;
  state.version += 1;
  state.adopted.push({ settings: v.settings, mode: outcome.mode, restarts: outcome.restarts });
  const up = v.runs.filter((r) => r.verdict.staysUp).length;
  const crash = outcome.restarts > 0 ? ' (The computation engine of the robot tab crashed and was restarted; these verdicts are from the fresh one.)' : '';
  state.verdictText = `${v.runs.length} gains on the nonlinear robot from a ${v.settings.tiltDeg}° tilt: ${up} stay${up === 1 ? 's' : ''} up, ${v.runs.length - up} fall${v.runs.length - up === 1 ? 's' : ''}.${crash}`;
  state.verdictKind = outcome.restarts > 0 ? 'error' : 'info';
  say(byId('plant-status'), state.verdictText, state.verdictKind);
  byId('plant-timing').textContent = `simulated in ${Math.round(outcome.elapsedMs)} ms ${outcome.mode === 'main-thread' ? 'on the page (this browser gave no worker)' : 'in a worker'}`;
  showCurrent();
  renderTable();
  fillLinearChoice(host.result().selected);
  fillSources();
  setSource(state.source, false);
  drawResponses(true);
  drawRobot(true);
}

/** Drops the running validation (its result is no longer wanted); the worker stays. */
function abandon() {
  const pending = state.pending;
  if (!pending) return;
  clearTimeout(pending.timer);
  state.pending = null;
  runner.abandon();
  setRunning(false);
  showProgress(null);
}

/** The verdicts shown are of an earlier setting: marked as such (class and words). */
function markEarlier() {
  if (!state.validation) return;
  byId('plant-table').classList.add('stale');
  const caption = byId('plant-table').querySelector('caption');
  if (caption) caption.textContent = 'Verdict of each gain on the nonlinear robot, for an earlier setting of the controls';
}

/** The verdicts shown are of the setting on screen. */
function showCurrent() {
  byId('plant-table').classList.remove('stale');
  const caption = byId('plant-table').querySelector('caption');
  if (caption) caption.textContent = 'Verdict of each gain on the nonlinear robot';
}

/** The progress line of a running validation (null: none runs). Not a live region: the status line says what matters. */
function showProgress(pending) {
  const bar = byId('plant-progress');
  const text = byId('plant-progress-text');
  bar.hidden = !pending;
  if (!pending) {
    text.textContent = '';
    return;
  }
  bar.max = Math.max(1, pending.total);
  bar.value = Math.min(pending.done, pending.total);
  const where = pending.mode === 'main-thread' ? 'on the page' : 'in a worker';
  text.textContent = `Simulating: ${pending.done} of ${pending.total} gains done, ${where}.${state.validation ? ' The verdicts below are of an earlier setting.' : ''}`;
}

/** Cancel while a validation runs, Simulate (again) when none does; focus moves from Cancel to Simulate. */
function setRunning(running) {
  const cancel = byId('plant-cancel');
  const run = byId('plant-run');
  const focused = document.activeElement;
  cancel.disabled = !running;
  run.disabled = running;
  if (!running && focused === cancel) run.focus();
}

/** What the table and the figure on screen are, after a refused update or a failure. */
function keptWords() {
  if (!state.validation) return '';
  if (state.fresh) {
    showCurrent();
    return ' The verdicts and responses shown are of the last valid settings.';
  }
  markEarlier();
  return ' The verdicts and responses shown are of an earlier setting of the controls, not the one on screen.';
}

/** The late peak's column heading, from the module's time (schema().plant.latePeakFrom). */
export function latePeakHeading() {
  return `Peak |θb| after ${schema().plant.latePeakFrom} s`;
}

/** The runs whose model says "fine" while the robot falls, in words ('' when there are none). */
export function misledWords(v) {
  const misled = v.runs.filter((r) => r.verdict.modelStaysUp && !r.verdict.staysUp).map((r) => r.label);
  if (!misled.length) return '';
  const one = misled.length === 1;
  return `${misled.join(', ')}: the model says it is fine, the robot falls. The model ${one ? 'the gain was' : 'each gain was'} designed on predicts θb within ±${v.settings.boundDeg}° for the whole horizon (dashed for the run chosen under "Its model's prediction"); the nonlinear robot under the same gain passes the bound.`;
}

function renderTable() {
  const v = state.validation;
  const head = el('thead', {}, [el('tr', {}, ['Gain', 'What it is', 'On the robot', 'Settling (2 %)', 'Overshoot', latePeakHeading(), 'Its model says'].map((t) => el('th', { text: t, attrs: { scope: 'col' } })))]);
  const rows = v.runs.map((r) => el('tr', {}, [
    el('th', { text: r.label, attrs: { scope: 'row' } }),
    el('td', { text: gainWhat(r), cls: 'what' }),
    el('td', { text: verdictWords(r.verdict), cls: r.verdict.staysUp ? 'up' : 'fell' }),
    el('td', { text: typeof r.verdict.settlingTime === 'number' ? `${r.verdict.settlingTime.toFixed(2)} s` : '–' }),
    // after a fall the swing and the peak say nothing about the controller
    el('td', { text: r.verdict.staysUp ? `${r.verdict.overshootPercent.toFixed(1)} %` : '–' }),
    el('td', { text: typeof r.verdict.latePeakDeg === 'number' ? `${r.verdict.latePeakDeg.toPrecision(3)}°` : '–' }),
    el('td', { text: r.reading, cls: r.verdict.modelStaysUp && !r.verdict.staysUp ? 'fell' : '' }),
  ]));
  for (const [label, why] of v.skipped) rows.push(el('tr', {}, [el('th', { text: label, attrs: { scope: 'row' } }), el('td', { text: `no gain: ${why}`, cls: 'failed', attrs: { colspan: '6' } })]));
  const misled = misledWords(v);
  byId('plant-reading').textContent = misled;
  byId('plant-reading').hidden = !misled;
  byId('plant-table').replaceChildren(el('caption', { cls: 'sr-only', text: 'Verdict of each gain on the nonlinear robot' }), head, el('tbody', {}, rows));
}

/** The gains whose model's prediction can be dashed: none, or one of the runs (default: the selected solve). */
function fillLinearChoice(selected) {
  const select = byId('plant-linear');
  const labels = state.validation.runs.map((r) => r.label);
  const options = [el('option', { text: 'none' }), ...labels.map((l) => el('option', { text: l }))];
  options[0].value = '';
  select.replaceChildren(...options);
  const chosen = state.linearChoice;
  select.value = chosen !== null && (chosen === '' || labels.includes(chosen)) ? chosen : (labels.includes(selected) ? selected : '');
}

/**
 * The animation's sources: the experiment and every run. It opens on the run of the selected
 * solve (the estimator chosen above), or keeps the source the user chose for that selection.
 */
function fillSources() {
  const select = byId('anim-source');
  const selected = host.result()?.selected;
  const options = [el('option', { text: 'the experiment (F0 with the exciting signal)' })];
  options[0].value = 'experiment';
  state.validation.runs.forEach((r, i) => {
    const o = el('option', { text: `on the plant: ${r.label} (${verdictWords(r.verdict)})` });
    o.value = `validation:${i}`;
    options.push(o);
  });
  select.replaceChildren(...options);
  const has = (value) => [...select.options].some((o) => o.value === value);
  const choice = state.sourceChoice;
  const ofSelected = state.validation.runs.findIndex((r) => r.label === selected);
  if (choice && choice.selected === selected && has(choice.value)) select.value = choice.value;
  else select.value = ofSelected >= 0 ? `validation:${ofSelected}` : 'experiment';
  setSource(select.value, false);
}

// ---- drawing ----

/** Draws a canvas (sized for the device pixel ratio) unless it already shows `key` at its size, or is hidden. */
function drawCanvas(canvas, key, force, draw) {
  drawIfChanged(canvas, key, force, () => {
    const dpr = sizeCanvas(canvas);
    drawn.set(canvas, { ...draw(dpr), dpr });
  });
}

function drawResponses(force) {
  if (!state.fresh) return;
  const canvas = byId('fig-plant-responses');
  const dashed = byId('plant-linear').value;
  drawCanvas(canvas, `${state.version}|${dashed}`, force, (dpr) => ({ layout: host.lab().drawResponses(canvas, dashed, dpr), kind: 'validation', index: '' }));
}

function sourceParts() {
  if (state.source.startsWith('validation:')) return ['validation', Number(state.source.slice(11)) || 0];
  return ['experiment', 0];
}

function drawRobot(force) {
  const canvas = byId('fig-robot');
  if (!host.result() || (state.source !== 'experiment' && !state.fresh)) return;
  const [source, run] = sourceParts();
  const at = state.playing ? state.clock / period() : state.row;
  drawCanvas(canvas, `${state.version}|${host.result().selected}|${JSON.stringify(host.config())}|${state.source}|${at}`, force, (dpr) => ({ layout: host.lab().drawRobot(canvas, source, run, at, dpr), kind: 'robot', index: '', frame: `${state.source}@${at}` }));
}

// ---- animation ----

function period() {
  return host.config()?.samplingPeriod ?? 0.01;
}

function setSource(value, redraw = true) {
  state.source = value;
  const [source, run] = sourceParts();
  try {
    // a run ends just past its fall: the animation stops there, with the body on the ground
    state.frames = host.result() ? host.lab().frameCount(source, source === 'validation' ? run : undefined) : 0;
  } catch {
    state.frames = 0;
  }
  const scrub = byId('anim-scrub');
  scrub.max = String(Math.max(0, state.frames - 1));
  setRow(Math.min(state.row, Math.max(0, state.frames - 1)), redraw);
}

function setRow(row, redraw = true) {
  state.row = Math.max(0, Math.min(row, Math.max(0, state.frames - 1)));
  state.clock = state.row * period();
  const scrub = byId('anim-scrub');
  if (Number(scrub.value) !== state.row) scrub.value = String(state.row);
  byId('anim-time').textContent = `${(state.row * period()).toFixed(2)} s`;
  scrub.setAttribute('aria-valuetext', `${(state.row * period()).toFixed(2)} seconds of ${((state.frames - 1) * period()).toFixed(2)}`);
  if (redraw) drawRobot(false);
}

function motionReduced() {
  return Boolean(reduced?.matches);
}

function syncMotion() {
  const play = byId('anim-play');
  const hint = byId('anim-hint');
  if (motionReduced()) {
    pause();
    play.disabled = true;
    play.title = 'Motion is reduced by your system setting';
    hint.dataset.reduced = 'true';
    hint.textContent = 'Motion is reduced (your system setting): a still frame is shown; step through the run with the time slider (arrow keys when it has focus). Side view: the wheel rolls by r·θw, the body tilts by θb (dashed: upright). Top view: the heading φ.';
  } else {
    play.disabled = false;
    play.removeAttribute('title');
    delete hint.dataset.reduced;
    hint.textContent = 'Side view: the wheel rolls by r·θw, the body tilts by θb (dashed: upright). Top view: the heading φ. Keyboard: focus the slider and use the arrow keys to step through the run.';
  }
}

function play() {
  if (motionReduced() || state.frames < 2) return;
  if (state.row >= state.frames - 1) setRow(0, false);
  state.playing = true;
  state.lastTick = performance.now();
  byId('anim-play').textContent = 'Pause';
  state.raf = requestAnimationFrame(tick);
}

function pause() {
  state.playing = false;
  if (state.raf) cancelAnimationFrame(state.raf);
  state.raf = 0;
  byId('anim-play').textContent = 'Play';
  drawRobot(false); // on the sample the slider shows
}

function tick(now) {
  state.raf = 0;
  if (!state.playing) return;
  if (!host.visible()) return pause();
  const speed = Number(byId('anim-speed').value);
  const dt = Math.min(0.1, Math.max(0, (now - state.lastTick) / 1000));
  state.lastTick = now;
  state.clock += dt * (SPEEDS.has(speed) ? speed : 1);
  const row = Math.floor(state.clock / period() + 1e-9);
  try {
    if (row >= state.frames - 1) {
      pause();
      setRow(state.frames - 1);
      return;
    }
    // Between samples the module interpolates, so the robot moves at the display's rate.
    const clock = state.clock;
    setRow(row, false);
    state.clock = clock;
    drawRobot(false);
  } catch (e) {
    pause();
    if (isTrap(e)) host.onTrap(e, 'drawing the animation');
    else throw e;
    return;
  }
  state.raf = requestAnimationFrame(tick);
}

/** Draws the tab (never waiting for a validation: one is started if the setting changed, and draws itself when it ends). */
function draw(force = false) {
  if (!host.visible() || !host.result()) return;
  try {
    validateIfNeeded();
    drawResponses(force);
    drawRobot(force);
  } catch (e) {
    if (isTrap(e)) host.onTrap(e, 'drawing the robot');
    else throw e;
  }
}

/**
 * Wires the plant tab. `host`: {lab(), result(), config(), guarded(fn), onTrap(e, during),
 * visible() (the tab is shown)}; `options.runner`: a ValidationRunner (tests). Returns
 * {draw(force), invalidate(), reset(), runner, state, …}.
 */
export function attachPlant(hostArg, options = {}) {
  host = hostArg;
  for (const f of PLANT_FIELDS) {
    const { lo, hi } = rangeOf(f.key);
    Object.assign(byId(f.id), { min: String(lo), max: String(hi) });
  }
  runner = options.runner ?? new ValidationRunner({ lab: () => host.lab() });
  state = {
    validation: null, // the last validation's verdicts, for the table
    fresh: false, // the lab holds that validation, of the result on screen and the settings on screen
    key: '', // the result and settings it is of ('' once the result on screen changed: the lab dropped it)
    verdictText: '', // the status line's words for it
    verdictKind: 'info',
    pending: null, // the running validation: {key, settings, job, total, done, restarted, timer}
    cancelledKey: '', // the setting whose validation the user cancelled: not started again until something changes or Simulate is pressed
    trapNext: false, // test hook: the next validation's worker traps (testhooks.js) before it starts
    adopted: [], // the settings and mode of every validation taken, in order (for the tests)
    linearChoice: null, // the user's choice of dashed prediction ('' none), or null: the selected solve
    sourceChoice: null, // the animation source the user chose, {value, selected}: kept while that solve stays selected
    version: 0,
    frames: 0,
    row: 0,
    playing: false,
    raf: 0,
    lastTick: 0,
    clock: 0, // seconds into the run
    source: 'experiment',
  };
  reduced = typeof matchMedia === 'function' ? matchMedia('(prefers-reduced-motion: reduce)') : null;

  byId('anim-play').addEventListener('click', host.guarded(() => (state.playing ? pause() : play())));
  byId('anim-scrub').addEventListener('input', host.guarded(() => {
    pause();
    setRow(Number(byId('anim-scrub').value) || 0);
  }));
  byId('anim-source').addEventListener('change', host.guarded(() => {
    pause();
    state.sourceChoice = { value: byId('anim-source').value, selected: host.result()?.selected };
    setSource(byId('anim-source').value);
  }));
  byId('plant-linear').addEventListener('change', host.guarded(() => {
    state.linearChoice = byId('plant-linear').value;
    drawResponses(false);
  }));
  for (const f of PLANT_FIELDS) byId(f.id).addEventListener('input', host.guarded(() => {
    validateIfNeeded();
  }));
  byId('plant-cancel').addEventListener('click', host.guarded(() => runner.cancel()));
  byId('plant-run').addEventListener('click', host.guarded(() => validateIfNeeded(true)));
  reduced?.addEventListener?.('change', host.guarded(syncMotion));
  syncMotion();
  document.addEventListener('click', host.guarded((e) => {
    const b = e.target.closest?.('button[data-study-export]');
    if (!b || !['fig-plant-responses', 'fig-robot'].includes(b.dataset.canvas)) return;
    const canvas = byId(b.dataset.canvas);
    if (b.dataset.studyExport === 'png') {
      if (drawn.get(canvas)) exportPng(canvas);
    } else if (state.fresh) {
      download(new Blob([host.lab().validationSvg(byId('plant-linear').value, '')], { type: 'image/svg+xml' }), 'ddpp-validation.svg');
    }
  }));

  return {
    state,
    runner,
    draw,
    /** The result on screen changed: a running validation is dropped, and one is started when the tab is next drawn. */
    invalidate() {
      state.key = '';
      state.fresh = false;
      state.cancelledKey = '';
      abandon();
      if (state.source === 'experiment') setSource('experiment', false);
    },
    /** After the page's module instance was replaced: nothing of the old one may be drawn. */
    reset() {
      pause();
      abandon();
      state.validation = null;
      state.fresh = false;
      state.key = '';
      state.cancelledKey = '';
    },
    /** Test hook: the next validation's worker module traps (testhooks.js) before it starts. */
    trapNextValidation() {
      state.trapNext = true;
    },
    play,
    pause,
    setRow,
  };
}
