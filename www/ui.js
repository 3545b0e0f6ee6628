// Small helpers of the page's tabs (app.js, form.js, studyui.js, plant.js, owndata.js): element
// lookup, the status lines, the error line beside a field, and redrawing a canvas only when what
// it shows has changed. DOM only; no module, no state beyond the canvases' last drawings.

import { figureScale } from './projector.js';

/** The element of `id` (or null). */
export const byId = (id) => document.getElementById(id);

/** Sets the text (and kind) of a status line only when it changes: a live region speaks each change once. */
export function say(node, text, kind = 'info') {
  if (node.textContent !== text) node.textContent = text;
  if (node.dataset.kind !== kind) node.dataset.kind = kind;
}

/** Shows `message` on the error line of field `id` (`${id}-error`) and marks its input (aria-invalid); null clears both. */
export function fieldError(id, message) {
  const input = byId(id);
  const err = byId(`${id}-error`);
  if (err) err.textContent = message ?? '';
  if (input) {
    if (message) input.setAttribute('aria-invalid', 'true');
    else input.removeAttribute('aria-invalid');
  }
}

/** What the last drawing of each canvas showed (its key and size). */
const drawnKeys = new WeakMap();

/**
 * Calls draw() unless `canvas` already shows `key` at its current size (and device pixel
 * ratio), or is hidden (in another tab); `force` draws in any case.
 */
export function drawIfChanged(canvas, key, force, draw) {
  if (!canvas || canvas.clientWidth === 0) return;
  const full = `${key}|${canvas.clientWidth}x${canvas.clientHeight}@${window.devicePixelRatio}×${figureScale()}`;
  if (!force && drawnKeys.get(canvas) === full) return;
  draw();
  drawnKeys.set(canvas, full);
}

/** Resolves once the page has shown its first results (the `ddpp:first-results` mark app.js sets). */
export function firstResults() {
  return new Promise((resolve) => {
    const seen = (list) => list.getEntriesByName('ddpp:first-results').length > 0;
    if (seen(performance)) return resolve();
    const observer = new PerformanceObserver((list) => {
      if (seen(list)) {
        observer.disconnect();
        resolve();
      }
    });
    observer.observe({ type: 'mark', buffered: true });
  });
}

/** Resolves once element `node` is shown (its `hidden` attribute removed), at once if it is. */
export function whenShown(node) {
  return new Promise((resolve) => {
    if (!node || !node.hidden) return resolve();
    const observer = new MutationObserver(() => {
      if (!node.hidden) {
        observer.disconnect();
        resolve();
      }
    });
    observer.observe(node, { attributes: true, attributeFilter: ['hidden'] });
  });
}
