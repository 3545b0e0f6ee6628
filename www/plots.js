// Small generic Canvas 2D plotting helpers: high-DPI canvases, nice ticks, axes with labels and
// units, line series, scatter markers and legends. No plotting library; no knowledge of ddpp.

/**
 * Colour-blind-safe palette (Okabe–Ito, with orange and sky darkened) plus greys. Every colour
 * that draws data has at least 3:1 contrast against the white plot background (WCAG 1.4.11);
 * DATA_COLORS lists them for the test that checks it.
 */
export const COLORS = {
  blue: '#0072B2',
  orange: '#B36B00',
  green: '#009E73',
  vermillion: '#D55E00',
  purple: '#CC79A7',
  sky: '#2A8FC7',
  black: '#222222',
  grey: '#767676',
  lightGrey: '#8c8c8c',
  grid: '#e6e6e6',
  band: 'rgba(0, 114, 178, 0.08)',
  bandEdge: '#0072B2',
  text: '#222222',
};

/** The colours that carry data (lines, markers, the data-window edges). */
export const DATA_COLORS = ['blue', 'orange', 'green', 'vermillion', 'purple', 'sky', 'black', 'grey', 'lightGrey', 'bandEdge'];

/** Canvas text follows the reader's font size: 12 px at the page's default 14 px root. */
function fontPx(base) {
  const root = typeof document === 'undefined' ? 14 : parseFloat(getComputedStyle(document.documentElement).fontSize) || 14;
  return `${(base * root) / 14}px system-ui, -apple-system, "Segoe UI", Roboto, sans-serif`;
}
let FONT = fontPx(12);
let SMALL_FONT = fontPx(11);
const SUPERSCRIPT = { '-': '⁻', 0: '⁰', 1: '¹', 2: '²', 3: '³', 4: '⁴', 5: '⁵', 6: '⁶', 7: '⁷', 8: '⁸', 9: '⁹' };

/** Sizes the canvas backing store for devicePixelRatio and returns a context drawing in CSS pixels. */
export function prepareCanvas(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const width = Math.max(1, canvas.clientWidth);
  const height = Math.max(1, canvas.clientHeight);
  const w = Math.round(width * dpr);
  const h = Math.round(height * dpr);
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
  }
  const ctx = canvas.getContext('2d');
  FONT = fontPx(12);
  SMALL_FONT = fontPx(11);
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, width, height);
  ctx.font = FONT;
  return { ctx, width, height };
}

/** The plot rectangle inside a canvas of the given size, leaving `margin` for ticks and labels. */
export function makeFrame(width, height, margin = {}) {
  const m = { left: 58, right: 12, top: 22, bottom: 40, ...margin };
  return { left: m.left, top: m.top, width: Math.max(10, width - m.left - m.right), height: Math.max(10, height - m.top - m.bottom) };
}

/** A linear map from the domain [d0, d1] to the range [r0, r1]. */
export function linearScale(d0, d1, r0, r1) {
  const span = d1 - d0 || 1;
  const f = (v) => r0 + ((v - d0) / span) * (r1 - r0);
  f.domain = [d0, d1];
  return f;
}

/** Minimum and maximum over several numeric arrays (finite values only), or null. */
export function extent(arrays) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const a of arrays) {
    for (const v of a) {
      if (Number.isFinite(v)) {
        if (v < lo) lo = v;
        if (v > hi) hi = v;
      }
    }
  }
  return lo <= hi ? [lo, hi] : null;
}

/** Round tick positions (1, 2, 5 × 10^k) covering [lo, hi], about `count` of them. */
export function niceTicks(lo, hi, count = 5) {
  if (!(Number.isFinite(lo) && Number.isFinite(hi))) return { ticks: [0], step: 1, lo: -1, hi: 1 };
  if (hi - lo < 1e-300) {
    const pad = Math.abs(lo) > 0 ? Math.abs(lo) * 0.1 : 1;
    lo -= pad;
    hi += pad;
  }
  const raw = (hi - lo) / Math.max(1, count);
  const mag = 10 ** Math.floor(Math.log10(raw));
  const norm = raw / mag;
  const step = (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * mag;
  const first = Math.floor(lo / step + 1e-9) * step;
  const last = Math.ceil(hi / step - 1e-9) * step;
  const ticks = [];
  for (let v = first; v <= last + step * 0.5; v += step) ticks.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  return { ticks, step, lo: first, hi: last };
}

/** Power of ten to factor out of tick labels (0 when the labels read well as they are). */
export function tickExponent(ticks) {
  const max = Math.max(...ticks.map(Math.abs));
  if (!(max > 0)) return 0;
  const e = Math.floor(Math.log10(max));
  return e < -2 || e > 3 ? e : 0;
}

/** "×10⁻³" for an exponent. */
export function powerLabel(e) {
  return `×10${String(e).split('').map((c) => SUPERSCRIPT[c] ?? c).join('')}`;
}

/** A tick label with as many decimals as the step needs. */
export function formatTick(v, step) {
  const decimals = Math.max(0, Math.min(10, -Math.floor(Math.log10(step) + 1e-9)));
  const s = v.toFixed(decimals);
  return s === '-0' || /^-0\.0*$/.test(s) ? s.slice(1) : s;
}

/** Scaled tick labels and the axis-label suffix for a tick set. */
function tickLabels(ticks, step) {
  const e = tickExponent(ticks);
  const f = 10 ** e;
  return { labels: ticks.map((t) => formatTick(t / f, step / f)), suffix: e ? ` ${powerLabel(e)}` : '' };
}

/** Draws grid, frame, ticks and labels; the y-axis unit is written as "label (unit)". */
export function drawAxes(ctx, frame, sx, sy, opts) {
  const { left, top, width, height } = frame;
  const xt = opts.xTicks;
  const yt = opts.yTicks;
  ctx.save();
  ctx.lineWidth = 1;
  ctx.strokeStyle = COLORS.grid;
  ctx.beginPath();
  for (const t of xt.ticks) {
    const x = Math.round(sx(t)) + 0.5;
    ctx.moveTo(x, top);
    ctx.lineTo(x, top + height);
  }
  for (const t of yt.ticks) {
    const y = Math.round(sy(t)) + 0.5;
    ctx.moveTo(left, y);
    ctx.lineTo(left + width, y);
  }
  ctx.stroke();
  ctx.strokeStyle = '#666';
  ctx.strokeRect(left + 0.5, top + 0.5, width, height);
  ctx.fillStyle = COLORS.text;
  ctx.font = SMALL_FONT;
  const xl = tickLabels(xt.ticks, xt.step);
  ctx.textAlign = 'center';
  ctx.textBaseline = 'top';
  xt.ticks.forEach((t, i) => ctx.fillText(xl.labels[i], sx(t), top + height + 4));
  const yl = tickLabels(yt.ticks, yt.step);
  ctx.textAlign = 'right';
  ctx.textBaseline = 'middle';
  yt.ticks.forEach((t, i) => ctx.fillText(yl.labels[i], left - 5, sy(t)));
  ctx.font = FONT;
  ctx.textAlign = 'center';
  ctx.textBaseline = 'bottom';
  ctx.fillText(withUnit(opts.xLabel, opts.xUnit, xl.suffix), left + width / 2, top + height + 36);
  ctx.translate(12, top + height / 2);
  ctx.rotate(-Math.PI / 2);
  ctx.textBaseline = 'middle';
  ctx.fillText(withUnit(opts.yLabel, opts.yUnit, yl.suffix), 0, 0);
  ctx.restore();
  if (opts.title) drawTitle(ctx, frame, opts.title, opts.titleLift);
}

/** "θb (×10⁻³ rad)" from a label, a unit and a power-of-ten suffix. */
function withUnit(label, unit, suffix) {
  const inside = `${suffix.trim()} ${unit ?? ''}`.trim();
  return inside ? `${label} (${inside})` : label;
}

/** Writes a title above the frame. */
export function drawTitle(ctx, frame, title, lift = 5) {
  ctx.save();
  ctx.font = `600 ${FONT}`;
  ctx.fillStyle = COLORS.text;
  ctx.textAlign = 'left';
  ctx.textBaseline = 'bottom';
  ctx.fillText(title, frame.left, frame.top - lift);
  ctx.restore();
}

/** Clips drawing to the frame (call ctx.restore() afterwards). */
export function clipTo(ctx, frame) {
  ctx.save();
  ctx.beginPath();
  ctx.rect(frame.left, frame.top, frame.width, frame.height);
  ctx.clip();
}

/** Draws one polyline through (xs[k], ys[k]); non-finite values break the line. */
export function drawLine(ctx, xs, ys, sx, sy, style = {}) {
  ctx.save();
  ctx.strokeStyle = style.color ?? COLORS.blue;
  ctx.lineWidth = style.width ?? 1.5;
  ctx.lineJoin = 'round';
  if (style.dash) ctx.setLineDash(style.dash);
  ctx.beginPath();
  let pen = false;
  const n = Math.min(xs.length, ys.length);
  for (let k = 0; k < n; k++) {
    const y = ys[k];
    if (!Number.isFinite(y)) {
      pen = false;
      continue;
    }
    const px = sx(xs[k]);
    const py = sy(y);
    if (pen) ctx.lineTo(px, py);
    else ctx.moveTo(px, py);
    pen = true;
  }
  ctx.stroke();
  ctx.restore();
}

/** Draws one marker of `shape` ('plus', 'cross', 'dot', 'circle', 'square', 'diamond', 'triangle') centred at (x, y). */
export function drawMarker(ctx, x, y, shape, size = 8, color = COLORS.black) {
  const r = size / 2;
  ctx.save();
  ctx.strokeStyle = color;
  ctx.fillStyle = color;
  ctx.lineWidth = 1.6;
  ctx.beginPath();
  switch (shape) {
    case 'plus':
      ctx.moveTo(x - r, y);
      ctx.lineTo(x + r, y);
      ctx.moveTo(x, y - r);
      ctx.lineTo(x, y + r);
      ctx.stroke();
      break;
    case 'cross':
      ctx.moveTo(x - r * 0.8, y - r * 0.8);
      ctx.lineTo(x + r * 0.8, y + r * 0.8);
      ctx.moveTo(x - r * 0.8, y + r * 0.8);
      ctx.lineTo(x + r * 0.8, y - r * 0.8);
      ctx.stroke();
      break;
    case 'dot':
      ctx.arc(x, y, r * 0.6, 0, 2 * Math.PI);
      ctx.fill();
      break;
    case 'square':
      ctx.rect(x - r * 0.75, y - r * 0.75, r * 1.5, r * 1.5);
      ctx.stroke();
      break;
    case 'diamond':
      ctx.moveTo(x, y - r);
      ctx.lineTo(x + r, y);
      ctx.lineTo(x, y + r);
      ctx.lineTo(x - r, y);
      ctx.closePath();
      ctx.stroke();
      break;
    case 'triangle':
      ctx.moveTo(x, y - r);
      ctx.lineTo(x + r, y + r * 0.8);
      ctx.lineTo(x - r, y + r * 0.8);
      ctx.closePath();
      ctx.stroke();
      break;
    default:
      ctx.arc(x, y, r * 0.8, 0, 2 * Math.PI);
      ctx.stroke();
  }
  ctx.restore();
}

/** Draws markers at points [[x, y], …]. */
export function drawMarkers(ctx, points, sx, sy, shape, size, color) {
  for (const [x, y] of points) {
    if (Number.isFinite(x) && Number.isFinite(y)) drawMarker(ctx, sx(x), sy(y), shape, size, color);
  }
}

/** Fills the vertical band x0 … x1 of the frame and marks its edges with dashed lines (the fill alone is too faint to see). */
export function shadeBand(ctx, frame, sx, x0, x1, color = COLORS.band) {
  const a = Math.max(frame.left, sx(x0));
  const b = Math.min(frame.left + frame.width, sx(x1));
  if (b <= a) return;
  ctx.save();
  ctx.fillStyle = color;
  ctx.fillRect(a, frame.top, b - a, frame.height);
  ctx.strokeStyle = COLORS.bandEdge;
  ctx.lineWidth = 1;
  ctx.setLineDash([5, 3]);
  ctx.beginPath();
  for (const x of [sx(x0), sx(x1)]) {
    if (x >= frame.left && x <= frame.left + frame.width) {
      ctx.moveTo(Math.round(x) + 0.5, frame.top);
      ctx.lineTo(Math.round(x) + 0.5, frame.top + frame.height);
    }
  }
  ctx.stroke();
  ctx.restore();
}

/** Width a legend of `items` needs, one entry per row. */
export function legendWidth(ctx, items) {
  ctx.save();
  ctx.font = SMALL_FONT;
  const w = Math.max(0, ...items.map((it) => ctx.measureText(it.label).width));
  ctx.restore();
  return w + 30;
}

/** Draws a legend box at (x, y); items are {label, color, line?: {dash}, marker?: shape}; returns its height. */
export function drawLegend(ctx, x, y, items, opts = {}) {
  const rowH = 15;
  const w = opts.width ?? legendWidth(ctx, items);
  const h = items.length * rowH + 6;
  ctx.save();
  ctx.font = SMALL_FONT;
  if (opts.box !== false) {
    ctx.fillStyle = 'rgba(255,255,255,0.88)';
    ctx.strokeStyle = '#bbb';
    ctx.lineWidth = 1;
    ctx.fillRect(x, y, w, h);
    ctx.strokeRect(x + 0.5, y + 0.5, w - 1, h - 1);
  }
  items.forEach((it, i) => {
    const cy = y + 3 + rowH * i + rowH / 2;
    if (it.marker) {
      drawMarker(ctx, x + 13, cy, it.marker, it.size ?? 8, it.color);
    } else {
      ctx.save();
      ctx.strokeStyle = it.color;
      ctx.lineWidth = it.width ?? 2;
      if (it.dash) ctx.setLineDash(it.dash);
      ctx.beginPath();
      ctx.moveTo(x + 5, cy);
      ctx.lineTo(x + 21, cy);
      ctx.stroke();
      ctx.restore();
    }
    ctx.fillStyle = COLORS.text;
    ctx.textAlign = 'left';
    ctx.textBaseline = 'middle';
    ctx.fillText(it.label, x + 26, cy);
  });
  ctx.restore();
  return h;
}

/** Width of a one-line legend of `items`. */
export function legendRowWidth(ctx, items) {
  ctx.save();
  ctx.font = SMALL_FONT;
  const w = items.reduce((sum, it) => sum + ctx.measureText(it.label).width + 28, 0) - 6;
  ctx.restore();
  return w;
}

/** Width of a plot title. */
function titleWidth(ctx, title) {
  if (!title) return 0;
  ctx.save();
  ctx.font = `600 ${FONT}`;
  const w = ctx.measureText(title).width;
  ctx.restore();
  return w;
}

/** Draws a one-line legend of line items ending at x (right-aligned), centred on y. */
export function drawLegendRow(ctx, right, y, items) {
  ctx.save();
  ctx.font = SMALL_FONT;
  ctx.textAlign = 'left';
  ctx.textBaseline = 'middle';
  const widths = items.map((it) => ctx.measureText(it.label).width + 28);
  let x = right - widths.reduce((a, b) => a + b, 0) + 6;
  items.forEach((it, i) => {
    ctx.save();
    ctx.strokeStyle = it.color;
    ctx.lineWidth = Math.max(2, it.width ?? 2);
    if (it.dash) ctx.setLineDash(it.dash);
    ctx.beginPath();
    ctx.moveTo(x, y);
    ctx.lineTo(x + 16, y);
    ctx.stroke();
    ctx.restore();
    ctx.fillStyle = COLORS.text;
    ctx.fillText(it.label, x + 20, y);
    x += widths[i];
  });
  ctx.restore();
}

/** A complete time-series plot: series are {x, y, color, width, dash, label}; opts as drawAxes plus band [x0, x1]. */
export function timeSeriesPlot(canvas, series, opts) {
  const { ctx, width, height } = prepareCanvas(canvas);
  const items = series.filter((s) => s.label).map((s) => ({ label: s.label, color: s.color, width: s.width, dash: s.dash }));
  const twoLines = items.length > 0 && titleWidth(ctx, opts.title) + legendRowWidth(ctx, items) + 6 > width - 58 - 12;
  const frame = makeFrame(width, height, { ...(twoLines ? { top: 36 } : {}), ...opts.margin });
  const xs = extent(series.map((s) => s.x)) ?? [0, 1];
  const ys = extent(series.map((s) => s.y)) ?? [-1, 1];
  const xTicks = niceTicks(xs[0], xs[1], Math.max(2, Math.floor(frame.width / 70)));
  const yTicks = niceTicks(ys[0], ys[1], Math.max(2, Math.floor(frame.height / 35)));
  const x0 = opts.tightX ? xs[0] : xTicks.lo;
  const x1 = opts.tightX ? xs[1] : xTicks.hi;
  const sx = linearScale(x0, x1, frame.left, frame.left + frame.width);
  const sy = linearScale(yTicks.lo, yTicks.hi, frame.top + frame.height, frame.top);
  xTicks.ticks = xTicks.ticks.filter((t) => t >= x0 - 1e-9 && t <= x1 + 1e-9);
  if (opts.band) shadeBand(ctx, frame, sx, opts.band[0], opts.band[1]);
  drawAxes(ctx, frame, sx, sy, { ...opts, xTicks, yTicks, titleLift: twoLines ? 20 : 5 });
  clipTo(ctx, frame);
  for (const s of series) drawLine(ctx, s.x, s.y, sx, sy, s);
  ctx.restore();
  if (items.length) drawLegendRow(ctx, frame.left + frame.width, frame.top - 9, items);
  return { frame, sx, sy };
}
