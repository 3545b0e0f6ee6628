// Interaction on top of the module's figures, through the layouts each drawing returns (pixel ↔
// data): dragging the desired poles on the z-plane (with keyboard equivalents), and a crosshair
// with readouts synchronised across the time plots (also from the keyboard).

import { drawn, toData, toPixel, states } from './figures.js';
import { fmt, poleText } from './format.js';

/** Largest pole modulus a drag may reach: strictly inside the unit circle. */
export const MAX_RADIUS = 0.995;
/** A pole dragged within this many CSS pixels of the real axis snaps onto it. */
const SNAP_PX = 8;
/** How far (CSS px) from a pole a press may start dragging it. */
const GRAB_PX = 14;

/** A pole rounded for the text field (4 decimals, or 3 significant digits when tiny). */
function roundPole(x) {
  if (x === 0) return 0;
  return Math.abs(x) >= 1e-3 ? Math.round(x * 1e4) / 1e4 : Number(x.toPrecision(3));
}

/** A pole list as the pole fields take it ("0.5, 0.3+0.2i, 0.3-0.2i"). */
export function polesText(poles) {
  return poles.map(poleText).join(', ');
}

/**
 * The real pole a real pole `i` splits with when dragged off the real axis: the nearest other
 * real pole (a pair snapped onto the axis is two equal real poles, so it reopens as it was), or
 * -1 when there is none (the pole then stays on the axis).
 */
export function splitPartnerOf(poles, i) {
  if (poles[i][1] !== 0) return -1;
  let best = -1;
  let dist = Infinity;
  poles.forEach(([r, m], j) => {
    if (j === i || m !== 0) return;
    const d = Math.abs(r - poles[i][0]);
    if (d < dist) {
      dist = d;
      best = j;
    }
  });
  return best;
}

/** The index of the complex conjugate partner of pole i, or -1 for a real pole. */
export function partnerOf(poles, i) {
  const [re, im] = poles[i];
  if (im === 0) return -1;
  let best = -1;
  let dist = Infinity;
  poles.forEach(([r, m], j) => {
    if (j === i) return;
    const d = Math.hypot(r - re, m + im);
    if (d < dist) {
      dist = d;
      best = j;
    }
  });
  return best;
}

/**
 * Moves pole `i` of `poles` to z = [re, im] under the rules of the page: a complex pole drags its
 * conjugate `partner` with it and snaps onto the real axis within `snap` (data units); a real
 * pole moves along the real axis, and splits with the real pole `split` (splitPartnerOf) into a
 * complex pair once it is dragged more than `snap` off the axis (back within `snap`, the pair
 * closes and `split` returns to where it was in `poles`); with no `split` a real pole stays on
 * the axis. Every pole stays strictly inside the unit circle. Returns the new list.
 */
export function movePole(poles, i, partner, z, snap, split = -1) {
  let [re, im] = z;
  const out = poles.map((p) => [...p]);
  if (partner < 0 && split >= 0 && Math.abs(im) >= snap) partner = split;
  else if (partner < 0) im = 0;
  else if (Math.abs(im) < snap) im = 0;
  const r = Math.hypot(re, im);
  if (r > MAX_RADIUS) {
    re *= MAX_RADIUS / r;
    im *= MAX_RADIUS / r;
  }
  re = roundPole(re);
  im = roundPole(im);
  // Keep the dragged pole on the side it started on (the list stays self-conjugate either way);
  // a real pole splitting goes to the side it was dragged to.
  const sign = poles[i][1] < 0 || (poles[i][1] === 0 && z[1] < 0) ? -1 : 1;
  // (+ 0: no −0 on the axis)
  out[i] = [re, sign * Math.abs(im) + 0];
  if (partner >= 0) out[partner] = [re, -sign * Math.abs(im) + 0];
  return out;
}

/** The CSS-pixel offset of a pointer event inside a canvas, in device pixels. */
function devicePoint(canvas, e, dpr) {
  const r = canvas.getBoundingClientRect();
  return [(e.clientX - r.left) * dpr, (e.clientY - r.top) * dpr];
}

/**
 * Makes the pole map on `canvas` (subsystem `sub`) draggable and keyboard-operable.
 * `host` gives the current desired poles (`poles(sub)`), whether editing is allowed
 * (`editable(sub)`), applies a moved list (`apply(sub, poles)`), and keeps the selected pole
 * (`select(sub, index)`, `selected(sub)`).
 */
export function attachPoleInteraction(canvas, sub, host) {
  let drag = null;
  /** The desired pole within grabbing distance of the pointer, or -1 (none, or editing is off). */
  const poleAt = (e) => {
    const d = drawn.get(canvas);
    if (!d || d.kind !== 'poles' || !host.editable(sub)) return -1;
    const [px, py] = devicePoint(canvas, e, d.dpr);
    let best = -1;
    let dist = GRAB_PX * d.dpr;
    host.poles(sub).forEach(([re, im], j) => {
      const [x, y] = toPixel(d.layout, re, im);
      const dd = Math.hypot(x - px, y - py);
      if (dd < dist) {
        dist = dd;
        best = j;
      }
    });
    return best;
  };
  // The cursor says what a press does: grab over a pole, grabbing while one is dragged.
  const cursor = (grab, grabbing) => {
    canvas.classList.toggle('can-grab', grab && !grabbing);
    canvas.classList.toggle('grabbing', grabbing);
  };
  canvas.addEventListener('pointerdown', (e) => {
    const best = poleAt(e);
    if (best < 0) return;
    e.preventDefault();
    canvas.setPointerCapture?.(e.pointerId);
    const poles = host.poles(sub);
    // the start list: a split pole's partner returns there when the pair closes again. The pole
    // moves from where it was by the pointer's movement, read in data units through the map as
    // drawn when the drag began: a layout change during the drag (a warning line above the map,
    // a legend entry inside it that shifts the plot area, a zoomed view re-fitted to the moved
    // pole) then changes neither where the pole goes nor how far a pixel moves it.
    const d = drawn.get(canvas);
    if (!d) return;
    drag = { index: best, partner: partnerOf(poles, best), split: splitPartnerOf(poles, best), start: poles, from: [e.clientX, e.clientY], layout: d.layout, dpr: d.dpr };
    cursor(true, true);
    host.select(sub, best);
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return void cursor(poleAt(e) >= 0, false);
    // toData is affine: the difference of two points is the movement in data units.
    const { layout, dpr } = drag;
    const origin = toData(layout, 0, 0);
    const moved = toData(layout, (e.clientX - drag.from[0]) * dpr, (e.clientY - drag.from[1]) * dpr);
    const [re0, im0] = drag.start[drag.index];
    const z = [re0 + moved[0] - origin[0], im0 + moved[1] - origin[1]];
    const snap = Math.abs(toData(layout, 0, SNAP_PX * dpr)[1] - origin[1]);
    host.apply(sub, movePole(drag.start, drag.index, drag.partner, z, snap, drag.split));
  });
  const end = (e) => {
    drag = null;
    cursor(e?.type === 'pointerup' && poleAt(e) >= 0, false);
  };
  canvas.addEventListener('pointerleave', () => {
    if (!drag) cursor(false, false);
  });
  canvas.addEventListener('pointerup', end);
  canvas.addEventListener('pointercancel', end);
  canvas.addEventListener('keydown', (e) => {
    if (!host.editable(sub)) return;
    const poles = host.poles(sub);
    if (!poles.length) return;
    let i = host.selected(sub);
    if (i < 0 || i >= poles.length) i = 0;
    const step = e.shiftKey ? 0.001 : 0.01;
    const moves = { ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, step], ArrowDown: [0, -step] };
    if (e.key === ']' || e.key === '[') {
      e.preventDefault();
      host.select(sub, (i + (e.key === ']' ? 1 : poles.length - 1)) % poles.length);
      return;
    }
    if (!Object.hasOwn(moves, e.key)) return;
    e.preventDefault();
    const [dx, dy] = moves[e.key];
    const partner = partnerOf(poles, i);
    const [re, im] = poles[i];
    // Up/down on a pair opens or closes it; on a real pole it splits it with the nearest other
    // real pole into a pair (none: it stays on the axis).
    host.apply(sub, movePole(poles, i, partner, [re + dx, im + (poles[i][1] < 0 ? -dy : dy)], step / 2, splitPartnerOf(poles, i)));
  });
}

/** The readout lines of a time plot at sample k: [label, value, unit]. */
function readout(result, kind, index, k) {
  const h = result.time[1] - result.time[0] || 1;
  const pf = result.prefiltered;
  const at = (times, t) => Math.round((t - (times[0] ?? 0)) / h);
  const t = result.time[k];
  if (kind === 'noise') {
    const st = states()[index];
    const j = at(pf.noiseTime, t);
    return [['raw', result.noise[k * 6 + index], st.unit], ['prefiltered', j >= 0 && j < pf.noiseTime.length ? pf.noise[j * 6 + index] : NaN, st.unit]];
  }
  if (kind === 'excitation') {
    const j = at(pf.excitationTime, t);
    return [['raw', result.excitation[k * 2 + index], 'V'], ['prefiltered', j >= 0 && j < pf.excitationTime.length ? pf.excitation[j * 2 + index] : NaN, 'V']];
  }
  const st = states()[index];
  return [['true', result.states[k * 6 + index], st.unit], ['measured', result.measured[k * 6 + index], st.unit]];
}

/**
 * A crosshair synchronised across the time plots `canvases`: pointer moves over one show the
 * same time in all, with each plot's values; focused plots follow ← → (Shift: ×10), Home, End,
 * and Esc hides it. `getResult()` is the result on screen.
 */
export function attachCrosshair(canvases, getResult) {
  const parts = canvases.map((canvas) => {
    const wrap = document.createElement('div');
    wrap.className = 'plot-wrap';
    canvas.replaceWith(wrap);
    const line = document.createElement('div');
    line.className = 'crosshair';
    line.hidden = true;
    const box = document.createElement('div');
    box.className = 'readout';
    box.hidden = true;
    wrap.append(canvas, line, box);
    canvas.tabIndex = 0;
    return { canvas, line, box };
  });
  let sample = -1;
  const show = (k) => {
    const result = getResult();
    if (!result) return;
    const samples = result.time.length;
    sample = Math.max(0, Math.min(samples - 1, k));
    const t = result.time[sample];
    for (const p of parts) {
      const d = drawn.get(p.canvas);
      if (!d || d.kind === 'poles') continue;
      const x = toPixel(d.layout, t, d.layout.y.min)[0] / d.dpr;
      const inside = x >= d.layout.plot.left / d.dpr && x <= d.layout.plot.right / d.dpr;
      p.line.hidden = !inside;
      p.box.hidden = !inside;
      if (!inside) continue;
      p.line.style.left = `${x}px`;
      p.line.style.top = `${d.layout.plot.top / d.dpr}px`;
      p.line.style.height = `${(d.layout.plot.bottom - d.layout.plot.top) / d.dpr}px`;
      const lines = readout(result, d.kind, d.index, sample).map(([label, v, unit]) => `${label} ${fmt(v)} ${unit}`);
      p.box.textContent = `t = ${fmt(t)} s · ${lines.join(' · ')}`;
      // Beside the line, on the side with more room, and kept whole inside the canvas: the box
      // may wrap (at most the canvas's width), and is shifted in from an edge it would cross.
      const width = p.canvas.clientWidth;
      p.box.style.right = '';
      p.box.style.left = '0px';
      const w = Math.min(p.box.offsetWidth, width);
      const want = x > width / 2 ? x - 6 - w : x + 6;
      p.box.style.left = `${Math.max(0, Math.min(width - w, want))}px`;
      p.box.style.top = `${d.layout.plot.top / d.dpr + 2}px`;
    }
  };
  const hide = () => {
    sample = -1;
    for (const p of parts) {
      p.line.hidden = true;
      p.box.hidden = true;
    }
  };
  for (const p of parts) {
    p.canvas.addEventListener('pointermove', (e) => {
      const d = drawn.get(p.canvas);
      const result = getResult();
      if (!d || !result) return;
      const [px] = devicePoint(p.canvas, e, d.dpr);
      const t = toData(d.layout, px, 0)[0];
      const h = result.time[1] - result.time[0] || 1;
      show(Math.round(t / h));
    });
    p.canvas.addEventListener('pointerleave', hide);
    p.canvas.addEventListener('blur', hide);
    p.canvas.addEventListener('keydown', (e) => {
      const result = getResult();
      if (!result) return;
      const n = result.time.length;
      const keys = { ArrowLeft: -1, ArrowRight: 1 };
      if (Object.hasOwn(keys, e.key)) {
        e.preventDefault();
        show((sample < 0 ? Math.floor(n / 2) : sample) + keys[e.key] * (e.shiftKey ? 10 : 1));
      } else if (e.key === 'Home' || e.key === 'End') {
        e.preventDefault();
        show(e.key === 'Home' ? 0 : n - 1);
      } else if (e.key === 'Escape') {
        hide();
      }
    });
  }
  return { show, hide, get sample() { return sample; } };
}
