// The page's figures (pole map, Figs. 2–4), drawn from a RunResult with the helpers of plots.js.

import {
  COLORS, prepareCanvas, linearScale, niceTicks, extent, drawAxes, drawMarkers, clipTo, drawLegend, legendWidth, timeSeriesPlot,
} from './plots.js';

/** State names and units, in the order of the robot state x = [θw, θb, θ̇w, θ̇b, φ, φ̇]. */
export const STATES = [
  { name: 'θw', unit: 'rad', what: 'wheel angle' },
  { name: 'θb', unit: 'rad', what: 'body pitch' },
  { name: 'θ̇w', unit: 'rad/s', what: 'wheel rate' },
  { name: 'θ̇b', unit: 'rad/s', what: 'pitch rate' },
  { name: 'φ', unit: 'rad', what: 'yaw angle' },
  { name: 'φ̇', unit: 'rad/s', what: 'yaw rate' },
];

/** Marker and colour of each solve label when it is not the selected one. */
const SOLVE_MARKERS = {
  LS: { marker: 'square', color: COLORS.orange },
  TLS: { marker: 'diamond', color: COLORS.green },
  'TLS+PF': { marker: 'triangle', color: COLORS.purple },
  'LS+PF': { marker: 'circle', color: COLORS.sky },
};
const SELECTED_STYLE = { marker: 'dot', color: COLORS.vermillion, size: 10 };

/** Channel i of a time series with `width` values per sample, given flat (Lab.runFast) or as rows (Lab.run). */
export function channel(series, width, i) {
  if (ArrayBuffer.isView(series)) {
    const out = new Float64Array(Math.floor(series.length / width));
    for (let k = 0; k < out.length; k++) out[k] = series[k * width + i];
    return out;
  }
  const out = new Float64Array(series.length);
  for (let k = 0; k < series.length; k++) out[k] = series[k][i];
  return out;
}

/** The data window [i h, (i + N) h] in seconds. */
function windowBand(config) {
  const h = config.samplingPeriod;
  const w = config.experiment.window;
  return [w.start * h, (w.start + w.length) * h];
}

/** Legend entries of a pole map, in drawing order of importance. */
function poleLegendItems(sub, selected, showOthers) {
  const items = [
    { label: 'desired Λ', marker: 'plus', color: COLORS.black, size: 10 },
    { label: `${selected}: eig(A+BF)`, ...SELECTED_STYLE },
    { label: 'initial gain: eig(A+BF₀)', marker: 'cross', color: COLORS.blue },
  ];
  if (showOthers) {
    for (const s of sub.solves) {
      if (s.label !== selected && s.outcome) items.push({ label: s.label, ...(SOLVE_MARKERS[s.label] ?? SOLVE_MARKERS.LS) });
    }
  }
  return items;
}

/** The square domain of a pole map: the unit disc, or the poles' extent when zoomed. */
function poleDomain(points, zoom) {
  if (!zoom) return [-1.15, 1.15, -1.15, 1.15];
  const re = extent([points.map((p) => p[0])]) ?? [-1, 1];
  const im = extent([points.map((p) => p[1])]) ?? [-1, 1];
  const half = Math.max(0.05, (re[1] - re[0]) / 2, (im[1] - im[0]) / 2) * 1.25;
  const cx = (re[0] + re[1]) / 2;
  const cy = (im[0] + im[1]) / 2;
  return [cx - half, cx + half, cy - half, cy + half];
}

/** Draws the pole map of one subsystem (paper Fig. 5): unit circle, desired, achieved and initial poles. */
export function drawPoleMap(canvas, sub, selected, opts = {}) {
  const { ctx, width, height } = prepareCanvas(canvas);
  const showOthers = opts.showOthers ?? true;
  const items = poleLegendItems(sub, selected, showOthers);
  const rows = Math.ceil(items.length / 2);
  const legendH = rows * 15 + 8;
  const side = Math.max(40, Math.min(width - 58 - 12, height - 12 - 40 - legendH));
  const frame = { left: Math.max(58, (width - side) / 2 + 20), top: 12, width: side, height: side };
  const solves = sub.solves.filter((s) => s.outcome);
  const all = [...sub.desiredPoles, ...sub.initialPoles, ...solves.flatMap((s) => s.outcome.closedLoopPoles)];
  const [x0, x1, y0, y1] = poleDomain(all, opts.zoom);
  const sx = linearScale(x0, x1, frame.left, frame.left + frame.width);
  const sy = linearScale(y0, y1, frame.top + frame.height, frame.top);
  const xTicks = niceTicks(x0, x1, 4);
  const yTicks = niceTicks(y0, y1, 4);
  xTicks.ticks = xTicks.ticks.filter((t) => t >= x0 && t <= x1);
  yTicks.ticks = yTicks.ticks.filter((t) => t >= y0 && t <= y1);
  drawAxes(ctx, frame, sx, sy, { xTicks, yTicks, xLabel: 'Re', yLabel: 'Im' });
  clipTo(ctx, frame);
  drawUnitCircle(ctx, sx, sy, frame);
  if (showOthers) {
    for (const s of solves) {
      if (s.label === selected) continue;
      const st = SOLVE_MARKERS[s.label] ?? SOLVE_MARKERS.LS;
      drawMarkers(ctx, s.outcome.closedLoopPoles, sx, sy, st.marker, 8, st.color);
    }
  }
  drawMarkers(ctx, sub.initialPoles, sx, sy, 'cross', 8, COLORS.blue);
  drawMarkers(ctx, sub.desiredPoles, sx, sy, 'plus', 12, COLORS.black);
  const sel = solves.find((s) => s.label === selected);
  if (sel) drawMarkers(ctx, sel.outcome.closedLoopPoles, sx, sy, SELECTED_STYLE.marker, SELECTED_STYLE.size, SELECTED_STYLE.color);
  ctx.restore();
  drawPoleLegend(ctx, items, 8, frame.top + frame.height + 38, width - 16);
}

/** The unit circle and the real and imaginary axes through the origin. */
function drawUnitCircle(ctx, sx, sy, frame) {
  ctx.save();
  ctx.strokeStyle = '#888';
  ctx.lineWidth = 1;
  ctx.beginPath();
  ctx.moveTo(frame.left, sy(0));
  ctx.lineTo(frame.left + frame.width, sy(0));
  ctx.moveTo(sx(0), frame.top);
  ctx.lineTo(sx(0), frame.top + frame.height);
  ctx.stroke();
  ctx.setLineDash([4, 3]);
  ctx.strokeStyle = '#555';
  ctx.beginPath();
  ctx.ellipse(sx(0), sy(0), Math.abs(sx(1) - sx(0)), Math.abs(sy(1) - sy(0)), 0, 0, 2 * Math.PI);
  ctx.stroke();
  ctx.restore();
}

/** Legend of a pole map in two columns below it. */
function drawPoleLegend(ctx, items, x, y, width) {
  const half = Math.ceil(items.length / 2);
  const colW = Math.min(width / 2, Math.max(legendWidth(ctx, items.slice(0, half)), 60));
  drawLegend(ctx, x, y, items.slice(0, half), { box: false, width: colW });
  drawLegend(ctx, x + colW + 4, y, items.slice(half), { box: false });
}

/** Fig. 2: raw and prefiltered measurement noise on state `i`. */
export function drawNoise(canvas, result, config, i) {
  const pf = result.prefiltered;
  const st = STATES[i];
  timeSeriesPlot(canvas, [
    { x: result.time, y: channel(result.noise, 6, i), color: COLORS.lightGrey, width: 1, label: 'raw' },
    { x: pf.noiseTime, y: channel(pf.noise, 6, i), color: COLORS.blue, width: 1.5, label: `prefiltered, M = ${pf.order}` },
  ], { title: `ε on ${st.name}`, xLabel: 'time', xUnit: 's', yLabel: `ε ${st.name}`, yUnit: st.unit, band: windowBand(config), tightX: true });
}

/** Fig. 3: raw and prefiltered exciting signal v_{i+1}. */
export function drawExcitation(canvas, result, config, i) {
  const pf = result.prefiltered;
  const v = channel(result.excitation, 2, i);
  timeSeriesPlot(canvas, [
    { x: result.time.slice(0, v.length), y: v, color: COLORS.lightGrey, width: 1, label: 'raw' },
    { x: pf.excitationTime, y: channel(pf.excitation, 2, i), color: COLORS.vermillion, width: 1.5, label: `prefiltered, M = ${pf.order}` },
  ], { title: `v${i + 1}`, xLabel: 'time', xUnit: 's', yLabel: `v${i + 1}`, yUnit: 'V', band: windowBand(config), tightX: true });
}

/** Fig. 4: true and measured closed-loop response of state `i`. */
export function drawState(canvas, result, config, i) {
  const st = STATES[i];
  const noisy = channel(result.noise, 6, i).some((x) => x !== 0);
  const series = [];
  if (noisy) series.push({ x: result.time, y: channel(result.measured, 6, i), color: COLORS.lightGrey, width: 1, label: 'measured' });
  series.push({ x: result.time, y: channel(result.states, 6, i), color: COLORS.green, width: 1.6, label: 'true' });
  timeSeriesPlot(canvas, series, { title: `${st.name} (${st.what})`, xLabel: 'time', xUnit: 's', yLabel: st.name, yUnit: st.unit, band: windowBand(config), tightX: true });
}

/** Draws a centred message on a canvas (used before the first result). */
export function drawMessage(canvas, text) {
  const { ctx, width, height } = prepareCanvas(canvas);
  ctx.fillStyle = COLORS.grey;
  ctx.textAlign = 'center';
  ctx.textBaseline = 'middle';
  ctx.fillText(text, width / 2, height / 2);
}

