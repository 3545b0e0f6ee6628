// The robot's parameters (Table 1 of the paper) in the page: one number input per parameter
// (symbol, name and unit from the module's robot::PARAMETERS), the robot presets (defined in
// the core, src/robot.rs presets() and src/config.rs robot_settings()), and the true plant's
// open-loop poles and input matrix beside the nominal model's, from the result on screen.
// Built with DOM calls only: no markup from strings.

import { addFields } from './form.js';
import { schema } from './schema.js';
import { fmt, fmtComplex, vectorText } from './format.js';

import { byId } from './ui.js';

/** What the module said about the robot: {parameters: [{key, symbol, name, unit}], presets: [...]}. */
let info = { parameters: [], presets: [] };

/** An element with a class and text. */
function el(tag, className, text) {
  const e = document.createElement(tag);
  if (className) e.className = className;
  if (text !== undefined) e.textContent = text;
  return e;
}

/**
 * Builds one input per robot parameter and the presets select, and adds the parameters to the
 * form's fields (form.js addFields: so they are filled, read, linked and shown with their errors like every other
 * control). `config` gives the sampling period, divisor and gain the presets are worked out for.
 */
export function buildRobotParams(api, config) {
  if (typeof api.robotPresets !== 'function') return;
  info = api.robotPresets(config);
  const grid = byId('robot-grid');
  grid.replaceChildren(...info.parameters.map((p) => {
    const id = `robot-${p.key}`;
    const wrap = el('div', 'field');
    const label = el('label', '', `${p.symbol} ${p.name} (${p.unit})`);
    label.htmlFor = id;
    const input = document.createElement('input');
    Object.assign(input, { id, type: 'number', step: 'any' });
    input.setAttribute('aria-describedby', `${id}-error`);
    const error = el('p', 'error');
    error.id = `${id}-error`;
    error.setAttribute('aria-live', 'polite');
    wrap.append(label, input, error);
    return wrap;
  }));
  addFields(info.parameters.map((p) => ({ id: `robot-${p.key}`, path: `robot.${p.key}`, kind: 'number' })));
  const select = byId('robot-preset');
  const custom = el('option', '', 'custom (edited)');
  custom.value = '';
  select.replaceChildren(...info.presets.map((p) => {
    const o = el('option', '', p.label);
    o.value = p.id;
    return o;
  }), custom);
  // Runs before the form's own change listener (which schedules the run): the inputs are set first.
  select.addEventListener('change', () => applyRobotPreset(select.value));
  grid.addEventListener('input', () => syncRobotPreset());
}

/** Sets the parameter inputs (and the initial gains) to robot preset `id`. */
function applyRobotPreset(id) {
  const p = info.presets.find((q) => q.id === id);
  if (!p) return;
  for (const { key } of info.parameters) byId(`robot-${key}`).value = String(p.robot[key]);
  byId('gain-sub1').value = vectorText(p.initialGain.sub1);
  byId('gain-sub2').value = vectorText(p.initialGain.sub2);
  syncRobotPreset();
}

/** Selects the preset the parameter inputs equal (or "custom"), and says which gain it runs with. */
export function syncRobotPreset() {
  const select = byId('robot-preset');
  if (!select || !info.presets.length) return;
  const match = info.presets.find((p) => info.parameters.every(({ key }) => Number(byId(`robot-${key}`).value) === p.robot[key]));
  select.value = match ? match.id : '';
  const note = byId('robot-preset-note');
  if (!match) note.textContent = 'Edited parameters: the initial gains F₁, F₂ must still keep this robot up (the run says so if they do not).';
  else if (match.gainSource === 'lqr') note.textContent = `${match.description}. The paper's initial gain (eq. 64) does not stabilise this robot, so the preset sets F₁, F₂ to the LQR design on its nominal model (the weights of eq. 64; true closed-loop spectral radii ${match.trueSpectralRadius.map((r) => fmt(r, 3)).join(', ')}).`;
  else note.textContent = `${match.description}. The paper's initial gain (eq. 64) stabilises it (true closed-loop spectral radii ${match.trueSpectralRadius.map((r) => fmt(r, 3)).join(', ')}).`;
}

/** s = ln(z) / h in 1/s for a discrete pole z = [re, im]. */
function continuousPole([re, im], h) {
  return [Math.log(Math.hypot(re, im)) / h, Math.atan2(im, re) / h];
}

/** A table with a caption, a header row and body rows of cells (text only). */
function table(caption, head, rows) {
  const t = el('table', 'numbers');
  t.append(el('caption', '', caption));
  const thead = el('thead');
  const hr = el('tr');
  for (const h of head) {
    const th = el('th', '', h);
    th.scope = 'col';
    hr.append(th);
  }
  thead.append(hr);
  const tbody = el('tbody');
  for (const r of rows) {
    const tr = el('tr');
    r.forEach((c, i) => {
      const td = el(i === 0 ? 'th' : 'td', '', c);
      if (i === 0) td.scope = 'row';
      tr.append(td);
    });
    tbody.append(tr);
  }
  t.append(thead, tbody);
  return t;
}

/** Shows the true plant beside the nominal model of the result on screen: open-loop poles and B. */
export function renderRobotModels(result, config) {
  const box = byId('robot-models');
  if (!box || !result) return;
  const h = config.samplingPeriod;
  const divisor = config.nominalInertiaDivisor;
  const parts = [el('p', 'hint', `True plant (eq. 60) and the nominal model of the initial design (eq. 61: inertias J ÷ ${fmt(divisor)}), sampled at h = ${fmt(h)} s. s = ln(z)/h.`)];
  result.subsystems.forEach((sub, s) => {
    const byModulus = (poles) => [...(poles ?? [])].sort((a, b) => Math.hypot(...b) - Math.hypot(...a) || b[1] - a[1]);
    const truth = byModulus(sub.truePoles);
    const nominal = byModulus(sub.nominalPoles);
    const rows = truth.map((z, i) => [
      `pole ${i + 1}`,
      fmtComplex(z), fmtComplex(continuousPole(z, h)),
      nominal[i] ? fmtComplex(nominal[i]) : '–', nominal[i] ? fmtComplex(continuousPole(nominal[i], h)) : '–',
    ]);
    const { states, subsystems } = schema();
    subsystems[s].forEach((k, i) => {
      const unit = `${states[k].unit}/V`;
      rows.push([`B: ${states[k].name} (${unit})`, fmt(sub.trueModel.b[i][0]), '', fmt(sub.nominalModel.b[i][0]), '']);
    });
    const t = table(`Subsystem ${s + 1}: open-loop poles and input matrix B`, ['', 'true z', 'true s (1/s)', 'nominal z', 'nominal s (1/s)'], rows);
    t.id = `robot-models-sub${s + 1}`;
    const scroll = el('div', 'scroll');
    scroll.tabIndex = 0;
    scroll.setAttribute('role', 'region');
    scroll.setAttribute('aria-label', `Subsystem ${s + 1} models`);
    scroll.append(t);
    parts.push(scroll);
  });
  box.replaceChildren(...parts);
}
