// The page's figures: sizing each canvas for devicePixelRatio and asking the module to draw into
// it (the drawing itself is Rust: src/figures, through plotters-canvas). What stays here is
// layout and the record of where each figure put its data (the layouts the interaction uses).

import { schema } from './schema.js';
import { figureScale, markerScale } from './projector.js';

/** The robot's states {name, unit, what}, in the order of x = [θw, θb, θ̇w, θ̇b, φ, φ̇] (the module's schema). */
export function states() {
  return schema().states;
}

/** What each canvas last drew: {layout, dpr, kind, index}; the interaction reads it. */
export const drawn = new WeakMap();

/** Sizes a canvas's backing store for devicePixelRatio; returns the ratio used. */
export function sizeCanvas(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(canvas.clientWidth * dpr));
  const h = Math.max(1, Math.round(canvas.clientHeight * dpr));
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
  }
  // The module draws in device pixels: no transform may linger on the context.
  canvas.getContext('2d')?.setTransform(1, 0, 0, 1, 0, 0);
  return dpr;
}

/**
 * Draws the pole map of subsystem `sub` (0, 1) from the lab's last result; `highlight` is a desired pole's index or -1;
 * `previous` the poles before the last edit (flat re, im pairs), drawn as ghosts.
 * The module scales text, lines and markers by the ratio it is given: dpr × figureScale() (larger in projector mode),
 * and the markers once more by markerScale() (so that in projector mode they grow even where the text cannot);
 * the layout it returns is in the canvas's device pixels either way.
 */
export function drawPoleMap(lab, canvas, sub, zoom, highlight, previous = new Float64Array(0)) {
  const dpr = sizeCanvas(canvas);
  const layout = lab.drawPoleMap(canvas, sub, zoom, highlight, dpr * figureScale(canvas), previous, markerScale(canvas));
  drawn.set(canvas, { layout, dpr, kind: 'poles', index: sub, zoom });
  return layout;
}

/** Draws a time-series panel: kind 'noise' | 'excitation' | 'state', with a state or input index. */
export function drawPanel(lab, canvas, kind, index) {
  const dpr = sizeCanvas(canvas);
  const layout = lab.drawPanel(canvas, kind, index, dpr * figureScale());
  drawn.set(canvas, { layout, dpr, kind, index });
  return layout;
}

/** The text a canvas shows in place of a figure (drawMessage), for the test hooks' figure(). */
export const shownText = new WeakMap();

/** Writes a centred message on a canvas (before the first result). */
export function drawMessage(canvas, text) {
  shownText.set(canvas, text);
  sizeCanvas(canvas);
  const ctx = canvas.getContext('2d');
  const dpr = window.devicePixelRatio || 1;
  ctx.save();
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, canvas.clientWidth, canvas.clientHeight);
  ctx.fillStyle = '#767676';
  ctx.font = '0.9rem system-ui, sans-serif';
  ctx.textAlign = 'center';
  ctx.textBaseline = 'middle';
  ctx.fillText(text, canvas.clientWidth / 2, canvas.clientHeight / 2);
  ctx.restore();
}

/** Device pixel → data through a layout (the inverse of the module's Layout::to_pixel). */
export function toData(layout, px, py) {
  const p = layout.plot;
  const tx = p.right > p.left ? (px - p.left) / (p.right - p.left) : 0.5;
  const ty = p.bottom > p.top ? (p.bottom - py) / (p.bottom - p.top) : 0.5;
  return [axisValue(layout.x, tx), axisValue(layout.y, ty)];
}

/** Data → device pixel through a layout. */
export function toPixel(layout, x, y) {
  const p = layout.plot;
  return [p.left + axisFraction(layout.x, x) * (p.right - p.left), p.bottom - axisFraction(layout.y, y) * (p.bottom - p.top)];
}

/** Position of v along an axis, 0 at min and 1 at max. */
function axisFraction(axis, v) {
  if (axis.log) return v > 0 ? (Math.log10(v) - Math.log10(axis.min)) / (Math.log10(axis.max) - Math.log10(axis.min)) : NaN;
  return axis.max !== axis.min ? (v - axis.min) / (axis.max - axis.min) : 0.5;
}

/** The value at position t along an axis. */
function axisValue(axis, t) {
  if (axis.log) return 10 ** (Math.log10(axis.min) + t * (Math.log10(axis.max) - Math.log10(axis.min)));
  return axis.min + t * (axis.max - axis.min);
}

/** Channel i of a flat sample-major series with `width` values per sample. */
export function channel(series, width, i) {
  const out = new Float64Array(Math.floor(series.length / width));
  for (let k = 0; k < out.length; k++) out[k] = series[k * width + i];
  return out;
}
