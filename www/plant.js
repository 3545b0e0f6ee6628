// The "On the robot" tab: every gain of the result on screen applied to the nonlinear robot
// (Lab.validate: eq. 50 from a tilt, no excitation), a verdict per gain and the θb responses,
// and the animation of the robot from the experiment or from any of those runs. The module
// simulates and draws; this file reads the three settings, fills the table and runs the clock.

import { el } from './tables.js';
import { sizeCanvas, drawn } from './figures.js';
import { download, exportPng } from './exports.js';
import { isTrap } from './engine.js';

const byId = (id) => document.getElementById(id);

/** The validation settings' fields: input id, key of ValidationSettings, label, range. */
export const PLANT_FIELDS = [
  { id: 'plant-tilt', key: 'tiltDeg', label: 'Initial body tilt', lo: -60, hi: 60, unit: '°' },
  { id: 'plant-horizon', key: 'horizon', label: 'Horizon', lo: 0.5, hi: 120, unit: ' s' },
  { id: 'plant-bound', key: 'boundDeg', label: 'Fall bound', lo: 1, hi: 89, unit: '°' },
];

/** Playback speeds the speed control offers. */
const SPEEDS = new Set([0.25, 0.5, 1, 2, 4]);

function fieldError(id, message) {
  const input = byId(id);
  const err = byId(`${id}-error`);
  if (err) err.textContent = message ?? '';
  if (message) input.setAttribute('aria-invalid', 'true');
  else input.removeAttribute('aria-invalid');
}

function say(node, text, kind = 'info') {
  if (node.textContent !== text) node.textContent = text;
  if (node.dataset.kind !== kind) node.dataset.kind = kind;
}

/** Reads the three settings; {settings} or {errors: [{id, message}]}. Rust checks the rest (tilt ≠ 0, bound above the tilt). */
export function readPlantSettings(values) {
  const settings = {};
  const errors = [];
  for (const f of PLANT_FIELDS) {
    const t = String(values[f.id] ?? '').trim();
    const v = Number(t);
    if (t === '' || !Number.isFinite(v) || v < f.lo || v > f.hi) errors.push({ id: f.id, message: `${f.label} must be a number from ${f.lo} to ${f.hi}${f.unit} (got "${t.slice(0, 40)}")` });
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

/**
 * Wires the plant tab. `host`: {lab(), result(), config(), guarded(fn), onTrap(e, during),
 * visible() (the tab is shown)}. Returns {draw(force), invalidate(), state}.
 */
export function attachPlant(host) {
  const state = {
    validation: null, // the last validation object (without its big arrays) for the table
    key: '', // the result and settings it is of
    linearChoice: null, // the user's choice of dashed linear response ('' none), or null: the selected solve
    version: 0,
    frames: 0,
    row: 0,
    playing: false,
    raf: 0,
    lastTick: 0,
    clock: 0, // seconds into the run
    source: 'experiment',
  };
  const drawnKeys = new WeakMap();
  const reduced = typeof matchMedia === 'function' ? matchMedia('(prefers-reduced-motion: reduce)') : null;

  function settingsFromInputs() {
    return readPlantSettings(Object.fromEntries(PLANT_FIELDS.map((f) => [f.id, byId(f.id).value])));
  }

  /** Runs the validation if the result or the settings changed since the last one. */
  function validateIfNeeded() {
    const result = host.result();
    if (!result || !host.visible()) return false;
    for (const f of PLANT_FIELDS) fieldError(f.id, null);
    const read = settingsFromInputs();
    const status = byId('plant-status');
    if (read.errors) {
      for (const e of read.errors) fieldError(e.id, e.message);
      say(status, `Not updated: ${read.errors[0].message}.${state.validation ? ' The responses shown are of the last valid settings.' : ''}`, 'error');
      return false;
    }
    const key = `${JSON.stringify(host.config())}|${JSON.stringify(read.settings)}|${result.selected}`;
    if (key === state.key && state.validation) return false;
    let v;
    const t0 = performance.now();
    try {
      v = host.lab().validate(read.settings);
    } catch (e) {
      if (isTrap(e)) {
        host.onTrap(e, 'simulating the gains on the robot');
        return false;
      }
      const message = e?.message ?? String(e);
      const f = PLANT_FIELDS.find((x) => message.startsWith(`validation.${x.key}`));
      if (f) fieldError(f.id, message.replace(`validation.${f.key}`, f.label));
      say(status, `Not updated: ${f ? message.replace(`validation.${f.key}`, f.label) : message}.${state.validation ? ' The responses shown are of the last valid settings.' : ''}`, 'error');
      return false;
    }
    const ms = performance.now() - t0;
    state.validation = v;
    state.key = key;
    state.version += 1;
    const up = v.runs.filter((r) => r.verdict.staysUp).length;
    say(status, `${v.runs.length} gains on the nonlinear robot from a ${v.settings.tiltDeg}° tilt: ${up} stay${up === 1 ? 's' : ''} up, ${v.runs.length - up} fall${v.runs.length - up === 1 ? 's' : ''} (simulated in ${Math.round(ms)} ms).`);
    renderTable();
    fillLinearChoice(result.selected);
    fillSources();
    return true;
  }

  function renderTable() {
    const v = state.validation;
    const head = el('thead', {}, [el('tr', {}, ['Gain', 'What it is', 'On the robot', 'Settling (2 %)', 'Overshoot', 'Peak |θb|'].map((t) => el('th', { text: t, attrs: { scope: 'col' } })))]);
    const rows = v.runs.map((r) => el('tr', {}, [
      el('th', { text: r.label, attrs: { scope: 'row' } }),
      el('td', { text: gainWhat(r), cls: 'what' }),
      el('td', { text: verdictWords(r.verdict), cls: r.verdict.staysUp ? 'up' : 'fell' }),
      el('td', { text: typeof r.verdict.settlingTime === 'number' ? `${r.verdict.settlingTime.toFixed(2)} s` : '–' }),
      el('td', { text: `${r.verdict.overshootPercent.toFixed(1)} %` }),
      el('td', { text: `${r.verdict.peakDeg.toPrecision(3)}°` }),
    ]));
    for (const [label, why] of v.skipped) rows.push(el('tr', {}, [el('th', { text: label, attrs: { scope: 'row' } }), el('td', { text: `no gain: ${why}`, cls: 'failed', attrs: { colspan: '5' } })]));
    byId('plant-table').replaceChildren(el('caption', { cls: 'sr-only', text: 'Verdict of each gain on the nonlinear robot' }), head, el('tbody', {}, rows));
  }

  /** The gains whose linear-model response can be dashed: none, or one of the runs (default: the selected solve). */
  function fillLinearChoice(selected) {
    const select = byId('plant-linear');
    const labels = state.validation.runs.map((r) => r.label);
    const options = [el('option', { text: 'none' }), ...labels.map((l) => el('option', { text: l }))];
    options[0].value = '';
    select.replaceChildren(...options);
    const chosen = state.linearChoice;
    select.value = chosen !== null && (chosen === '' || labels.includes(chosen)) ? chosen : (labels.includes(selected) ? selected : '');
  }

  function fillSources() {
    const select = byId('anim-source');
    const before = select.value;
    const options = [el('option', { text: 'the experiment (F0 with the exciting signal)' })];
    options[0].value = 'experiment';
    state.validation.runs.forEach((r, i) => {
      const o = el('option', { text: `on the plant: ${r.label} (${verdictWords(r.verdict)})` });
      o.value = `validation:${i}`;
      options.push(o);
    });
    select.replaceChildren(...options);
    select.value = [...select.options].some((o) => o.value === before) ? before : 'experiment';
    setSource(select.value, false);
  }

  // ---- drawing ----

  function drawCanvas(canvas, key, force, draw) {
    if (!canvas || canvas.clientWidth === 0) return;
    const full = `${key}|${canvas.clientWidth}x${canvas.clientHeight}@${window.devicePixelRatio}`;
    if (!force && drawnKeys.get(canvas) === full) return;
    const dpr = sizeCanvas(canvas);
    drawn.set(canvas, { ...draw(dpr), dpr });
    drawnKeys.set(canvas, full);
  }

  function drawResponses(force) {
    if (!state.validation) return;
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
    if (!host.result() || (state.source !== 'experiment' && !state.validation)) return;
    const [source, run] = sourceParts();
    const at = state.playing ? state.clock / period() : state.row;
    drawCanvas(canvas, `${state.version}|${host.result().selected}|${JSON.stringify(host.config())}|${state.source}|${at}`, force, (dpr) => ({ layout: host.lab().drawRobot(canvas, source, run, at, dpr), kind: 'robot', index: '' }));
  }

  // ---- animation ----

  function period() {
    return host.config()?.samplingPeriod ?? 0.01;
  }

  function setSource(value, redraw = true) {
    state.source = value;
    const [source] = sourceParts();
    try {
      state.frames = host.result() ? host.lab().frameCount(source) : 0;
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
    const b = byId('anim-play');
    b.textContent = 'Pause';
    b.setAttribute('aria-pressed', 'true');
    state.raf = requestAnimationFrame(tick);
  }

  function pause() {
    state.playing = false;
    if (state.raf) cancelAnimationFrame(state.raf);
    state.raf = 0;
    const b = byId('anim-play');
    b.textContent = 'Play';
    b.setAttribute('aria-pressed', 'false');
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

  byId('anim-play').addEventListener('click', host.guarded(() => (state.playing ? pause() : play())));
  byId('anim-scrub').addEventListener('input', host.guarded(() => {
    pause();
    setRow(Number(byId('anim-scrub').value) || 0);
  }));
  byId('anim-source').addEventListener('change', host.guarded(() => {
    pause();
    setSource(byId('anim-source').value);
  }));
  byId('plant-linear').addEventListener('change', host.guarded(() => {
    state.linearChoice = byId('plant-linear').value;
    drawResponses(false);
  }));
  for (const f of PLANT_FIELDS) byId(f.id).addEventListener('input', host.guarded(() => {
    if (validateIfNeeded()) draw(true);
  }));
  reduced?.addEventListener?.('change', host.guarded(syncMotion));
  syncMotion();
  document.addEventListener('click', host.guarded((e) => {
    const b = e.target.closest?.('button[data-study-export]');
    if (!b || !['fig-plant-responses', 'fig-robot'].includes(b.dataset.canvas)) return;
    const canvas = byId(b.dataset.canvas);
    if (b.dataset.studyExport === 'png') {
      if (drawn.get(canvas)) exportPng(canvas);
    } else if (state.validation) {
      download(new Blob([host.lab().validationSvg(byId('plant-linear').value, '')], { type: 'image/svg+xml' }), 'ddpp-validation.svg');
    }
  }));

  function draw(force = false) {
    if (!host.visible() || !host.result()) return;
    try {
      const changed = validateIfNeeded();
      if (!state.validation) return;
      if (changed) setSource(state.source, false);
      drawResponses(force || changed);
      drawRobot(force || changed);
    } catch (e) {
      if (isTrap(e)) host.onTrap(e, 'drawing the robot');
      else throw e;
    }
  }

  return {
    state,
    draw,
    /** The result on screen changed: the validation is redone when the tab is next drawn. */
    invalidate() {
      state.key = '';
      if (state.source === 'experiment') setSource('experiment', false);
    },
    /** After the module instance was replaced: nothing of the old one may be drawn. */
    reset() {
      pause();
      state.validation = null;
      state.key = '';
    },
    play,
    pause,
    setRow,
  };
}
