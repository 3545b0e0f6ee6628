// The page: wires the controls to one ddpp Lab, redraws on every change (coalesced to one
// animation frame), keeps the last good result on screen when an input is wrong, and keeps the
// configuration in the URL hash.

import { drawPoleMap, drawPanel, drawMessage, drawn, shownText } from './figures.js';
import { attachPoleInteraction, attachCrosshair, polesText } from './interact.js';
import { attachDamping } from './damping.js';
import { exportPng, exportSvg, exportCsv, exportJson } from './exports.js';
import { exportReport } from './report.js';
import { attachTabs } from './tabs.js';
import { applyEmbed, buildSnippetTool } from './embed.js';
import { renderMetrics, renderPoleTable, renderMatrices, renderDiagnostics, unstableSolves } from './tables.js';
import { fmt } from './format.js';
import { buildNoiseGrid, fillForm, readForm, syncFromSlider, syncSliders, syncDerived, fieldIdForPath, showErrors, clearErrors, fields, controlOf } from './form.js';
import { linkFromHash, hashForConfig } from './urlstate.js';
import { clone, sameJson } from './paths.js';
import { matrixText } from './format.js';
import { isTrap, rawExportsOf } from './engine.js';
import { testHooksWanted, trapInstance } from './testhooks.js';
import { attachStudies } from './studyui.js';
import { attachPlant } from './plant.js';
import { attachLesson, isLessonHash } from './lessonplayer.js';
import { byId, drawIfChanged } from './ui.js';
import { buildRobotParams, syncRobotPreset, renderRobotModels } from './robotparams.js';
import { createChanges } from './changes.js';
import { inWords, editCaused, atEdited } from './fieldwords.js';
import { showStale } from './stale.js';
import { renderReading } from './tablereading.js';

const HASH_DELAY = 250;

/**
 * Everything the page keeps between events, in one object (sealed: nothing is added to it later).
 *
 * @typedef {object} PageState
 * @property {object|null} api the module's exports (engine.js loadEngine), of the live instance
 * @property {object|null} lab the page's Lab (its last result is the one on screen)
 * @property {(() => Promise<object>)|null} reload loads a fresh instance, after a trap
 * @property {boolean} restarting a fresh instance is being loaded; events wait
 * @property {number} restarts how many times the module trapped and was replaced
 * @property {boolean} trapNextRun test hook (testhooks.js): the next run traps, to exercise the recovery
 * @property {{config: object, presetId: (string|null)}|null} lastGood the setting of the result on screen
 * @property {number[]} poleSelection the desired pole chosen on each pole map (keyboard, drag), or -1
 * @property {string[]|null} embed the panels of an embedded page, or null
 * @property {object|null} crosshair the time plots' crosshair (interact.js)
 * @property {object|null} defaults the module's default configuration
 * @property {object[]} presets the Table 2 presets
 * @property {object|null} paper the paper's Table 2 values (paperTable())
 * @property {object|null} base configuration the controls are read over (fields without a control come from here)
 * @property {object|null} config configuration of the result on screen
 * @property {object|null} result last good RunResult
 * @property {string|null} activePreset the preset the setting on screen equals, if any
 * @property {string|null} modifiedFrom the preset the setting was changed from, if any
 * @property {boolean} fromLink the controls were filled from the URL hash and have not run yet
 * @property {string} notice message kept in the status line after a fallback
 * @property {boolean} needRun a run is scheduled for the next frame
 * @property {boolean} needDraw a redraw is scheduled for the next frame
 * @property {boolean} framePending an animation frame is requested
 * @property {number} renderCount results rendered so far
 * @property {number} hashTimer the pending URL-hash update (a timer id, 0 for none)
 * @property {number} lastRunMs time the last Lab.runFast took (ms)
 * @property {object|null} tabs the result tabs (tabs.js attachTabs)
 * @property {object|null} studies the studies tab (studyui.js attachStudies)
 * @property {object|null} plant the robot tab (plant.js attachPlant)
 * @property {object|null} lesson the lesson player (lesson.js attachLesson)
 * @property {number[]} lessonPole the pole a lesson step highlights: [subsystem, index], or [-1, -1]
 * @property {ReturnType<typeof createChanges>} changes what the last edit changed: ghost poles, marked Table 2 cells (changes.js)
 * @property {string|null} edited the control the user edited last (its error is shown there when the edit caused it)
 */

/** @type {PageState} */
const state = Object.seal({
  api: null,
  lab: null,
  reload: null,
  restarting: false,
  restarts: 0,
  trapNextRun: false,
  lastGood: null,
  poleSelection: [-1, -1],
  embed: null,
  crosshair: null,
  defaults: null,
  presets: [],
  paper: null,
  base: null,
  config: null,
  result: null,
  activePreset: null,
  modifiedFrom: null,
  fromLink: false,
  notice: '',
  needRun: false,
  needDraw: false,
  framePending: false,
  renderCount: 0,
  hashTimer: 0,
  lastRunMs: 0,
  tabs: null,
  studies: null,
  plant: null,
  lesson: null,
  lessonPole: [-1, -1],
  changes: createChanges(),
  edited: null,
});

/**
 * Writes the global status line (a polite live region); `kind` is 'ok', 'error' or 'info'.
 * Unchanged text is not rewritten, so a screen reader hears a message once, not on every
 * slider step; timings go to the separate, silent #timing line.
 */
function setStatus(text, kind = 'info') {
  const s = byId('status');
  if (s.textContent !== text) s.textContent = text;
  if (s.dataset.kind !== kind) s.dataset.kind = kind;
}

/** Writes the silent timing line (not a live region). */
function setTiming(text) {
  const t = byId('timing');
  if (t && t.textContent !== text) t.textContent = text;
}

/** Shows an error that stopped the page from starting (e.g. the wasm module failed to load). */
export function showFatal(e) {
  const msg = e?.message ?? String(e);
  const s = document.getElementById('status');
  if (s) {
    s.textContent = `ddpp could not start: ${msg}. Is pkg/ (the wasm-pack build) next to www/ and served over HTTP?`;
    s.dataset.kind = 'error';
  }
  console.warn('ddpp could not start:', e);
}

/** Schedules a run (and redraw) on the next animation frame; repeated calls coalesce. */
function scheduleRun() {
  state.needRun = true;
  requestFrame();
}

/** Schedules a redraw of the current result without recomputing. */
function scheduleDraw() {
  state.needDraw = true;
  requestFrame();
}

/** Requests one animation frame for pending work. */
function requestFrame() {
  if (state.framePending) return;
  state.framePending = true;
  requestAnimationFrame(onFrame);
}

/** Does the pending work of this frame (nothing while a fresh module instance is loading). */
function onFrame() {
  state.framePending = false;
  if (state.restarting) return;
  try {
    if (state.needRun) {
      state.needRun = false;
      state.needDraw = false;
      update();
    } else if (state.needDraw) {
      state.needDraw = false;
      if (state.result) renderAll();
    }
  } catch (e) {
    reportBug(e);
  }
}

/** Reads the controls, runs the Lab and redraws; on any error keeps the last result on screen. */
function update() {
  clearErrors();
  let read;
  try {
    read = readForm(state.base, state.api.parsePoles);
  } catch (e) {
    if (isTrap(e)) return void recoverFromTrap(e, 'reading the pole lists');
    throw e;
  }
  const { config, errors } = read;
  if (errors.length) {
    rejectInput(errors, errors.length === 1 ? errors[0].message : `${errors[0].message} (and ${errors.length - 1} more)`);
    return;
  }
  const t0 = performance.now();
  let result;
  try {
    if (state.trapNextRun) {
      state.trapNextRun = false;
      trapInstance(rawExportsOf(state.api));
    }
    result = runLab(config);
  } catch (e) {
    if (isTrap(e)) return void recoverFromTrap(e, 'computing this setting');
    // The module's errors carry the field they are about (errors as data: field, code, value);
    // the page says it with the controls' labels, at the control just edited when that edit is the cause.
    let message = inWords(e?.message ?? String(e), fields());
    let id = typeof e?.field === 'string' ? fieldIdForPath(e.field) : null;
    const edited = state.edited;
    if (edited && edited !== id && editCaused(edited, fields(), config, state.lastGood?.config, state.api.validateConfig)) {
      message = atEdited(edited, message);
      id = edited;
    }
    rejectInput(id ? [{ id, message }] : [], message);
    return;
  }
  state.lastRunMs = performance.now() - t0;
  state.changes.adopt(state.result);
  state.result = result;
  state.config = config;
  state.plant?.invalidate();
  state.lastGood = { config: clone(config), presetId: state.activePreset };
  state.fromLink = false;
  showStale(false);
  scheduleHash();
  renderAll();
  const sims = state.lab.simulations();
  const unstable = unstableSolves(result);
  if (unstable.length) {
    // Current, but wrong: said in words, in the warning style (the text changes only when the set of unstable solves does).
    const which = [0, 1].map((s) => {
      const here = unstable.filter((u) => u.sub === s).sort((a, b) => Number(b.selected) - Number(a.selected));
      if (!here.length) return null;
      const names = here.map((u) => `${u.label}${u.selected ? ' (selected)' : ''}`);
      const list = names.length > 1 ? `${names.slice(0, -1).join(', ')} and ${names.at(-1)}` : names[0];
      return `${list} in subsystem ${s + 1}`;
    }).filter(Boolean).join('; ');
    setStatus(`${state.notice}Results are up to date · selected solve ${result.selected} · warning: unstable closed loop (a pole with |z| ≥ 1) with the gain of ${which}: see the table`, state.notice ? 'error' : 'warning');
  } else {
    setStatus(`${state.notice}Results are up to date · selected solve ${result.selected}`, state.notice ? 'error' : 'ok');
  }
  setTiming(`updated in ${state.lastRunMs.toFixed(1)} ms · ${sims} simulation${sims === 1 ? '' : 's'} since the page loaded`);
}

/**
 * Replaces a module instance that trapped: loads a fresh one, puts the controls back at the last
 * setting that worked (the one whose results are on screen, so results and controls agree) and
 * says what happened. Events wait until it is done.
 */
async function recoverFromTrap(error, during) {
  if (state.restarting) return;
  state.restarting = true;
  state.restarts += 1;
  console.warn('ddpp: the WebAssembly module trapped; loading a fresh instance', error);
  setStatus(`The computation engine crashed while ${during}; restarting it…`, 'error');
  try {
    const api = await state.reload();
    state.api = api;
    state.lab = new api.Lab();
    state.studies?.reset(api);
    state.plant?.reset();
  } catch (e) {
    state.restarting = false;
    showFatal(e);
    return;
  }
  state.restarting = false;
  const good = state.lastGood ?? { config: clone(state.defaults), presetId: defaultPreset(state.defaults) };
  state.notice = `The computation engine crashed while ${during} (an internal error: please report it) and was restarted; the controls are back at the last setting that worked. `;
  loadConfig(clone(good.config), good.presetId);
}

/** Runs the Lab: runFast (time series as Float64Arrays) when the package has it, else run. */
function runLab(config) {
  return typeof state.lab.runFast === 'function' ? state.lab.runFast(config) : state.lab.run(config);
}

/** Shows input errors beside their controls and in the status line; falls back to the defaults for a bad link. */
function rejectInput(errors, message) {
  showErrors(errors);
  const words = inWords(message, fields());
  if (state.fromLink) {
    fallBackToDefaults(`The link's settings are not valid (${words}); showing the defaults instead. `);
    return;
  }
  const kept = state.result ? ' The results shown are from the last valid setting.' : '';
  setStatus(`Not updated: ${words}.${kept}`, 'error');
  showStale(Boolean(state.result));
  // The error of the control just edited is shown where the user is looking.
  const at = errors.find((x) => x.id === state.edited);
  if (at) byId(`${at.id}-error`)?.scrollIntoView({ block: 'nearest' });
}

/** Replaces the controls by the defaults after a bad link, keeping `notice` in the status line. */
function fallBackToDefaults(notice) {
  state.notice = notice;
  state.fromLink = false;
  loadConfig(clone(state.defaults), defaultPreset(state.defaults));
  setStatus(notice, 'error');
}

/** Redraws every table and figure from the current result; `force` also redraws plots whose data did not change. */
function renderAll(force = false) {
  const r = state.result;
  const c = state.config;
  drawFigures(r, c, force); // first: reading canvas sizes after the tables change would force a layout
  renderMetrics(byId('metrics'), r, paperColumn());
  state.changes.markTable(byId('metrics'));
  renderReading(byId('metrics-reading'), r, c);
  renderPoleTable(byId('pole-table'), r);
  renderMatrices(byId('matrices'), r);
  renderDiagnostics(byId('diagnostics'), byId('warnings'), r);
  byId('model-label').textContent = `${r.selected} solve`;
  renderRigNote(byId('rig-note'), c, r);
  renderRobotModels(r, c);
  state.studies?.refresh();
  state.studies?.draw(force);
  state.plant?.draw(force);
  state.lesson?.afterRender();
  state.renderCount += 1;
  if (state.renderCount === 1) performance.mark('ddpp:first-results');
}

/** The note above the metrics when the experiment is measured as a rig or its inputs saturate (hidden otherwise). */
function renderRigNote(note, config, result) {
  const e = config.experiment;
  const parts = [];
  if (e.measurement.kind === 'rig') {
    const counts = e.measurement.countsPerRevolution;
    const initial = result.subsystems.map((s) => fmt(s.initialRigSpectralRadius ?? NaN, 3)).join(' and ');
    const sees = e.feedback === 'measured' ? 'the controller sees this reading' : 'the controller sees the true state (feedback from the true state)';
    parts.push(`Measured as a rig: angles by encoders of ${counts} counts per revolution (steps of ${fmt((2 * Math.PI / counts) * 1000, 3)} mrad), velocities by backward difference; ${sees}. δλ(Ad) still judges eig(A+BF); the “closed loop” rows add the rig's own loop with differenced velocities (the initial gain's: ρ = ${initial}).`);
  }
  if (e.saturation.enabled) {
    const [c1, c2] = result.clipped ?? [0, 0];
    parts.push(`Inputs clipped to ±${e.saturation.limit} V: ${c1} samples of u1 and ${c2} of u2.`);
  }
  const text = parts.join(' ');
  if (note.textContent !== text) note.textContent = text;
  note.hidden = text === '';
}

/** Draws the pole maps and Figs. 2–4 through the module (the time series only when the data they show changed). */
function drawFigures(r, c, force) {
  const zoom = byId('pole-zoom').checked;
  r.subsystems.forEach((_, s) => {
    const canvas = byId(`fig-pole-sub${s + 1}`);
    const pole = state.lessonPole[0] === s ? state.lessonPole[1] : -1; // a lesson step's highlighted pole
    if (canvas.clientWidth > 0) drawPoleMap(state.lab, canvas, s, zoom, document.activeElement === canvas ? state.poleSelection[s] : pole, state.changes.ghosts(s));
  });
  // The records depend on these settings only; solver, poles and target change the solves alone.
  const data = JSON.stringify([c.robot, c.samplingPeriod, c.initialGain, c.experiment]);
  const filtered = `${data}|M=${c.solver.prefilter.order}`;
  for (const i of [0, 1, 4]) drawIfChanged(byId(`fig-noise-${i}`), filtered, force, () => drawPanel(state.lab, byId(`fig-noise-${i}`), 'noise', i));
  for (const i of [0, 1]) drawIfChanged(byId(`fig-exc-${i}`), filtered, force, () => drawPanel(state.lab, byId(`fig-exc-${i}`), 'excitation', i));
  for (let i = 0; i < 6; i++) drawIfChanged(byId(`fig-state-${i}`), data, force, () => drawPanel(state.lab, byId(`fig-state-${i}`), 'state', i));
}

/** The pole maps' side of the interaction: current poles, edits and the selected pole. */
const poleHost = {
  /** Desired poles of subsystem s on screen ([re, im] in the field's order). */
  poles: (s) => (state.result?.subsystems[s]?.desiredPoles ?? []).map((p) => [...p]),
  /** Poles can be moved unless the target is explicit (then they are eig(Ad)). */
  editable: () => byId('target-kind').value !== 'explicit',
  /** Writes a moved pole list into the field, as typing would, and reruns. */
  apply(s, poles) {
    const input = byId(`poles-sub${s + 1}`);
    input.value = polesText(poles);
    input.dispatchEvent(new Event('input', { bubbles: true }));
    announcePole(s, poles);
  },
  select(s, i) {
    state.poleSelection[s] = i;
    announcePole(s, poleHost.poles(s));
    scheduleDraw();
  },
  selected: (s) => state.poleSelection[s],
};

/** Says which desired pole is selected and where (a polite live region beside the maps). */
function announcePole(s, poles) {
  const i = state.poleSelection[s];
  const p = poles[i];
  if (!p) return;
  const text = p[1] === 0 ? String(p[0]) : `${p[0]}${p[1] < 0 ? '−' : '+'}${Math.abs(p[1])}i`;
  byId('pole-live').textContent = `Λ${s + 1}, pole ${i + 1} of ${poles.length}: ${text}`;
}

/** Wires the figures' interaction and export buttons. */
function attachFigureTools() {
  [0, 1].forEach((s) => {
    const canvas = byId(`fig-pole-sub${s + 1}`);
    attachPoleInteraction(canvas, s, poleHost);
    canvas.addEventListener('focus', () => {
      if (state.poleSelection[s] < 0) state.poleSelection[s] = 0;
      announcePole(s, poleHost.poles(s));
      scheduleDraw();
    });
    canvas.addEventListener('blur', scheduleDraw);
  });
  state.crosshair = attachCrosshair([...document.querySelectorAll('canvas.timeplot')], () => state.result);
  attachDamping({ api: () => state.api, period: () => state.config?.samplingPeriod ?? 0.1, poles: poleHost.poles, selected: poleHost.selected, apply: poleHost.apply, editable: poleHost.editable, guarded });
  document.addEventListener('click', guarded((e) => {
    const b = e.target.closest?.('button[data-export]');
    if (!b || !state.result) return;
    const kind = b.dataset.export;
    if (kind === 'csv') exportCsv(state.lab);
    else if (kind === 'json') exportJson(state.lab);
    else if (kind === 'report') exportReport(reportHost(), setStatus);
    else {
      const canvas = byId(b.dataset.canvas);
      if (!canvas) return;
      if (kind === 'png') exportPng(canvas);
      else exportSvg(state.lab, canvas);
    }
  }));
}

/** What the report holds beyond the setting: the active preset, and the Monte Carlo and the validation on screen when they are of this setting. */
function reportHost() {
  const mc = state.studies?.studies?.montecarlo;
  const plant = state.plant?.state;
  return {
    config: state.config,
    preset: state.activePreset,
    montecarlo: mc?.summary && sameJson(mc.config, state.config) ? { config: mc.config, summary: mc.summary } : null,
    validation: plant?.fresh && plant.validation?.settings ? plant.validation.settings : null,
  };
}

/** The paper's Table 2 column for the preset of the result on screen, as {label, values: {metricKey: value}}, or null. */
function paperColumn() {
  // The preset of the result on screen: while an edit of it is refused, that result (and so its
  // paper column) stays, dimmed.
  const id = state.lastGood?.presetId ?? null;
  if (!id) return null;
  const col = state.paper.columns.indexOf(id);
  if (col < 0) return null;
  const values = Object.fromEntries(state.paper.metrics.map((m, k) => [m, state.paper.values[col][k]]));
  return { label: id === 'initial' ? '(initial)' : `(${id})`, values };
}

/** The preset a configuration equals, preferring the last ((d) over (initial), which share one). */
function defaultPreset(config) {
  const matches = state.presets.filter((p) => sameJson(p.config, config));
  return matches.length ? matches.at(-1).id : null;
}

/** Fills the controls from a configuration and schedules a run. */
function loadConfig(config, presetId) {
  state.base = config;
  state.edited = null;
  state.activePreset = presetId;
  state.modifiedFrom = null;
  clearErrors();
  fillForm(config);
  syncRobotPreset();
  updatePresetUi();
  scheduleRun();
}

/** Loads the configuration the URL hash describes, or the defaults (with an error) when it is bad. */
function loadFromHash() {
  const hash = location.hash.replace(/^#/, '');
  state.notice = '';
  if (isLessonHash(hash)) return void state.lesson.open(hash);
  if (state.lesson?.active()) state.lesson.close(false);
  if (!hash) {
    state.embed = null;
    applyEmbed(null);
    loadConfig(clone(state.defaults), defaultPreset(state.defaults));
    return;
  }
  let link;
  try {
    link = linkFromHash(state.api, hash);
  } catch (e) {
    if (isTrap(e)) return void recoverFromTrap(e, 'reading the link');
    fallBackToDefaults(`The link's settings are not valid (${e?.message ?? e}); showing the defaults instead. `);
    return;
  }
  state.fromLink = true;
  state.embed = link.embed;
  applyEmbed(state.embed);
  loadConfig(link.config, link.presetId ?? defaultPreset(link.config));
}

/** Writes the hash soon, at most once per HASH_DELAY ms (browsers throttle frequent history updates). */
function scheduleHash() {
  if (state.hashTimer) return;
  state.hashTimer = setTimeout(() => {
    state.hashTimer = 0;
    guarded(writeHash)();
  }, HASH_DELAY);
}

/** The hash of the setting on screen (no embed list): the preset alone, its differences from the defaults, or ''. */
function settingHash() {
  if (!state.config) return '';
  const plain = sameJson(state.config, state.defaults) && state.activePreset === defaultPreset(state.defaults);
  return plain ? '' : hashForConfig(state.api, state.config, state.activePreset);
}

/** Writes the current configuration into the URL hash (without adding history entries). */
function writeHash() {
  if (!state.config || state.restarting || state.lesson?.active()) return; // a lesson's step owns the URL
  let hash = '';
  try {
    hash = settingHash();
  } catch (e) {
    if (isTrap(e)) return void recoverFromTrap(e, 'writing the link');
    throw e;
  }
  if (state.embed) hash = `${hash ? `${hash}&` : ''}embed=${state.embed.join(',')}`;
  const url = `${location.pathname}${location.search}${hash ? `#${hash}` : ''}`;
  if (url !== `${location.pathname}${location.search}${location.hash}`) history.replaceState(null, '', url);
  byId('permalink').href = hash ? `#${hash}` : '#';
}

/** Creates one button per Table 2 preset. */
function buildPresetButtons() {
  const box = byId('presets');
  box.replaceChildren(...state.presets.map((p) => {
    const b = document.createElement('button');
    b.type = 'button';
    b.className = 'preset';
    b.dataset.preset = p.id;
    b.textContent = p.id === 'initial' ? '(initial)' : `(${p.id})`;
    b.title = `${p.label}: ${p.description}`;
    b.setAttribute('aria-pressed', 'false');
    b.setAttribute('aria-label', `Preset ${p.label}`);
    b.addEventListener('click', guarded(() => applyPreset(p.id)));
    return b;
  }));
}

/** Sets every control from preset `id` and marks it active. */
function applyPreset(id) {
  const p = state.presets.find((q) => q.id === id);
  if (!p) return;
  state.notice = '';
  loadConfig(clone(p.config), id);
}

/** Shows which preset is active, or that the settings were modified from one. */
function updatePresetUi() {
  for (const b of byId('presets').querySelectorAll('button')) b.setAttribute('aria-pressed', String(b.dataset.preset === state.activePreset));
  const status = byId('preset-status');
  const active = state.presets.find((p) => p.id === state.activePreset);
  if (active) status.textContent = `active: ${active.label} — ${active.description}`;
  else if (state.modifiedFrom) status.textContent = `modified from preset (${state.modifiedFrom})`;
  else status.textContent = 'custom setting';
  status.dataset.kind = active ? 'active' : 'modified';
  status.title = status.textContent; // the line is cut to one line (style.css): its whole text on hover
}

/** Handles any edit of a control. */
function onControlInput(e) {
  const el = e.target;
  if (!el || !el.id || el.closest('#controls') === null || el.closest('#embed-tool')) return;
  state.edited = controlOf(el.id);
  syncFromSlider(el) || syncSliders();
  syncDerived();
  if (el.id === 'target-kind' && el.value === 'explicit') prefillExplicit();
  state.notice = '';
  if (state.activePreset) {
    state.modifiedFrom = state.activePreset;
    state.activePreset = null;
    updatePresetUi();
  }
  scheduleRun();
}

/** Fills empty Ad/Bd text areas with the current target pair, a valid starting point for editing. */
function prefillExplicit() {
  if (!state.result) return;
  state.result.subsystems.forEach((sub, s) => {
    const ad = byId(`ad-sub${s + 1}`);
    const bd = byId(`bd-sub${s + 1}`);
    if (!ad.value.trim()) ad.value = matrixText(sub.target.a);
    if (!bd.value.trim()) bd.value = matrixText(sub.target.b);
  });
}

/** Sets the prefilter order control to `m` (and turns the prefilter on), as typing would. */
function setPrefilterOrder(m) {
  const enabled = byId('pf-enabled');
  if (!enabled.checked) {
    enabled.checked = true;
    enabled.dispatchEvent(new Event('change', { bubbles: true }));
  }
  const input = byId('pf-order');
  input.value = String(m);
  input.dispatchEvent(new Event('input', { bubbles: true }));
}

/** Draws a fresh seed (the module's getrandom, i.e. crypto.getRandomValues) into the seed input named by the button; the value stays visible so the run can be reproduced. */
function newSeed(button) {
  const input = byId(button.dataset.seed);
  input.value = String(state.api.freshSeed());
  input.dispatchEvent(new Event('input', { bubbles: true }));
}

/** Reports an unexpected exception in the status line instead of letting it escape (a trap restarts the module). */
function reportBug(e) {
  if (isTrap(e)) {
    recoverFromTrap(e, 'updating the page');
    return;
  }
  setStatus(`internal error (please report): ${e?.message ?? e}`, 'error');
  console.error(e);
}

/** Wraps an event handler so that no exception escapes it. */
function guarded(fn) {
  return (...args) => {
    try {
      fn(...args);
    } catch (e) {
      reportBug(e);
    }
  };
}

/** Attaches every event listener. */
function attachListeners() {
  const form = byId('controls');
  form.addEventListener('input', guarded(onControlInput));
  form.addEventListener('change', guarded(onControlInput));
  form.addEventListener('submit', (e) => e.preventDefault());
  for (const b of document.querySelectorAll('.seed-button')) b.addEventListener('click', guarded(() => newSeed(b)));
  byId('reset').addEventListener('click', guarded(() => {
    state.notice = '';
    loadConfig(clone(state.defaults), defaultPreset(state.defaults));
  }));
  // The skip link moves focus without touching the URL hash, which holds the setting.
  document.querySelector('.skip-link')?.addEventListener('click', (e) => {
    e.preventDefault();
    byId('results').focus();
  });
  byId('pole-zoom').addEventListener('change', scheduleDraw);
  window.addEventListener('hashchange', guarded(loadFromHash));
  window.addEventListener('resize', scheduleDraw);
  if (typeof ResizeObserver === 'function') new ResizeObserver(scheduleDraw).observe(byId('results'));
}

/** Draws placeholders in the canvases until the first result arrives. */
function drawPlaceholders() {
  for (const c of document.querySelectorAll('#panel-overview canvas.plot, #panel-signals canvas.plot')) drawMessage(c, 'computing…');
}

/** Exposes hooks for the browser tests and benchmarks, only when the page was opened with the test flag (testhooks.js). */
function exposeHooks() {
  if (!testHooksWanted()) return;
  window.ddpp = Object.freeze({
    /** Redraws every table and figure from the current result; returns the time taken in ms. */
    redraw() {
      const t = performance.now();
      if (state.result) renderAll(true);
      return performance.now() - t;
    },
    /** Reads the controls, runs and redraws synchronously; returns the time taken in ms. */
    update() {
      const t = performance.now();
      update();
      return performance.now() - t;
    },
    /** Makes the next run trap the module (testhooks.js trapInstance), to test the recovery. */
    trapOnNextRun() {
      state.trapNextRun = true;
    },
    get result() { return state.result; },
    get config() { return state.config; },
    get renderCount() { return state.renderCount; },
    /** Time (ms) the last Lab.run took. */
    get lastRunMs() { return state.lastRunMs; },
    get activePreset() { return state.activePreset; },
    /** Where the figure on canvas `id` put its data ({layout, dpr, kind, index}), for tests. */
    figure: (id) => {
      const d = drawn.get(byId(id));
      if (d) return JSON.parse(JSON.stringify(d));
      const text = shownText.get(byId(id));
      return text === undefined ? null : { kind: 'message', text };
    },
    /** Selects a results tab by its panel id ('panel-signals', …). */
    showTab: (id) => state.tabs.select(id),
    /** The crosshair of the time plots (show(k), hide(), sample). */
    get crosshair() { return state.crosshair; },
    /** How many times the module trapped and was replaced. */
    get restarts() { return state.restarts; },
    /** True while a fresh module instance is loading. */
    get restarting() { return state.restarting; },
    simulations: () => state.lab.simulations(),
    /** The studies tab: its runner and the last Monte Carlo and sweep ({summary, outcome, config}). */
    get studies() { return state.studies; },
    /** The page's Lab (its last result draws "this seed" in the studies' figures). */
    get lab() { return state.lab; },
    /** The plant tab: its state (validation summary, animation row, playing). */
    get plant() { return state.plant; },
    /** The lesson player: current ({title, step, steps, caption, setting} or null). */
    get lesson() { return state.lesson; },
  });
}

/**
 * Starts the page with the wasm exports ({Lab, defaults, presets, paperTable, parsePoles,
 * version, decodeHash, encodeHash}); `reload` resolves to a fresh instance's exports.
 */
export function start(api, reload) {
  try {
    state.api = api;
    state.reload = reload;
    state.defaults = api.defaults();
    state.presets = api.presets();
    state.paper = api.paperTable();
    state.lab = new api.Lab();
    byId('version').textContent = `v${api.version()}`;
    buildNoiseGrid();
    buildRobotParams(api, state.defaults);
    buildPresetButtons();
    attachListeners();
    attachFigureTools();
    state.tabs = attachTabs(document.querySelector('.tabs'), () => scheduleDraw());
    const shown = (...ids) => () => ids.some((id) => byId(id)?.getClientRects().length > 0);
    const host = {
      api: () => state.api,
      lab: () => state.lab,
      config: () => state.config,
      result: () => state.result,
      guarded,
      onTrap: (e, during) => recoverFromTrap(e, during),
      restarting: () => state.restarting,
    };
    state.studies = attachStudies({ ...host, visible: shown('card-montecarlo', 'card-sweep'), setPrefilterOrder });
    state.plant = attachPlant({ ...host, visible: shown('card-plant', 'card-animation') });
    const snippetTool = buildSnippetTool(byId('embed-tool-body'), () => settingHash());
    byId('embed-tool').addEventListener('toggle', () => snippetTool.refresh());
    state.lesson = attachLesson({
      guarded,
      showTab: (id) => state.tabs.select(id),
      highlightPole: (sub, index) => { state.lessonPole = [sub, index]; },
      loadSetting: (hash) => {
        const link = linkFromHash(state.api, hash);
        state.notice = '';
        loadConfig(link.config, link.presetId ?? defaultPreset(link.config));
      },
      leave: () => writeHash(),
      nothingShown: () => {
        if (!state.config) loadConfig(clone(state.defaults), defaultPreset(state.defaults));
      },
    });
    exposeHooks();
    drawPlaceholders();
    loadFromHash();
  } catch (e) {
    showFatal(e);
  }
}
