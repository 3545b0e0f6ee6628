// Projector mode: larger type (tables and labels at 18 px or more), larger figure text and
// markers, and on a wide screen the controls, Fig. 5 and Table 2 on one screen (www/style.css,
// html.projector). A toggle button with aria-pressed; the choice is kept in localStorage (a
// reading preference of this browser, not part of the setting in the URL).

const KEY = 'ddpp.projector';

/** How much larger the figures draw their text, lines and markers in projector mode. */
export const PROJECTOR_FIGURE_SCALE = 1.5;

/**
 * The pole maps' width (CSS px) at which their legend, drawn in the canvas under the plot, still
 * has two columns at scale 1; a pole map grows its text and markers only beyond it (up to
 * PROJECTOR_FIGURE_SCALE), since at 1280×720 it shares the screen with the controls and Table 2.
 */
const POLE_MAP_BASE_WIDTH = 290;

/** Whether projector mode is on. */
export function projectorOn() {
  return document.documentElement.classList.contains('projector');
}

/**
 * The factor on a figure's text, line and marker sizes: 1, or in projector mode
 * PROJECTOR_FIGURE_SCALE; for a pole map (`canvas` given) as much of it as its width allows.
 */
export function figureScale(canvas = null) {
  if (!projectorOn()) return 1;
  if (!canvas) return PROJECTOR_FIGURE_SCALE;
  return Math.min(PROJECTOR_FIGURE_SCALE, Math.max(1, canvas.clientWidth / POLE_MAP_BASE_WIDTH));
}

/**
 * The pole maps' extra factor on their marker sizes: in projector mode their markers are
 * PROJECTOR_FIGURE_SCALE times the plain size, whatever part of it figureScale(canvas) gives.
 */
export function markerScale(canvas) {
  return projectorOn() ? PROJECTOR_FIGURE_SCALE / figureScale(canvas) : 1;
}

/** The stored choice (false when storage is unavailable or holds anything but "on"). */
function stored() {
  try {
    return localStorage.getItem(KEY) === 'on';
  } catch {
    return false;
  }
}

/** Turns projector mode on or off, updates the button, keeps the choice and asks for a redraw. */
export function setProjector(on, button = document.getElementById('projector')) {
  document.documentElement.classList.toggle('projector', on);
  if (button) button.setAttribute('aria-pressed', String(on));
  try {
    localStorage.setItem(KEY, on ? 'on' : 'off');
  } catch {
    // Storage may be unavailable (privacy settings, sandboxed iframes): the mode is just not kept.
  }
  // The page redraws its figures on resize; the figures' keys include figureScale().
  window.dispatchEvent(new Event('resize'));
}

/** Wires the toggle button and applies the stored choice. */
export function attachProjector(button = document.getElementById('projector')) {
  const on = stored();
  document.documentElement.classList.toggle('projector', on);
  if (!button) return;
  button.setAttribute('aria-pressed', String(on));
  button.addEventListener('click', () => setProjector(button.getAttribute('aria-pressed') !== 'true', button));
}
