// Sizing of an embedded page by its parent: when the course page runs the optional script
// www/embed-parent.js, that script asks this page (in the iframe) for its height, and sets the
// iframe to it, so the panels show without an inner scroll bar.
//
// The exchange, checked on both sides (docs/deploy.md, "An iframe that fits its content"):
//   parent → page  {type: 'ddpp-embed', version: 1, request: 'size'}, posted to the page's origin;
//   page → parent  {type: 'ddpp-embed', version: 1, height: N}, posted only to the origin of the
//                  window that asked, and only if that window is this page's parent.
// A request is accepted only from window.parent, from a real (not opaque) http(s) origin, and
// only with exactly these keys and values. The first origin accepted is the only one answered
// afterwards. Once sizing, the page marks <html data-embed-sizing>, and the stylesheet lets the
// controls column grow with the page instead of scrolling inside it.

export const TYPE = 'ddpp-embed';
export const VERSION = 1;
/** Heights posted are clamped to this range (px). */
export const MAX_HEIGHT = 20000;

/** True when `data` is a plain object with exactly the keys and values of `want`. */
export function exactly(data, want) {
  if (data === null || typeof data !== 'object' || Array.isArray(data)) return false;
  const proto = Object.getPrototypeOf(data);
  if (proto !== Object.prototype && proto !== null) return false;
  const keys = Object.keys(data);
  return keys.length === Object.keys(want).length && keys.every((k) => Object.hasOwn(want, k) && want[k](data[k]));
}

const HELLO = { type: (v) => v === TYPE, version: (v) => v === VERSION, request: (v) => v === 'size' };

/** The origin to answer for a message event `event`, or null when it is not a valid request from `parent`. */
export function acceptRequest(event, parent, self) {
  if (!parent || parent === self || event.source !== parent) return null;
  const origin = event.origin;
  if (typeof origin !== 'string' || !/^https?:\/\/[^/?#\s]+$/.test(origin)) return null;
  return exactly(event.data, HELLO) ? origin : null;
}

/** The message that reports `height` (px, rounded up and clamped). */
export function sizeMessage(height) {
  const h = Math.min(MAX_HEIGHT, Math.max(0, Math.ceil(Number(height) || 0)));
  return { type: TYPE, version: VERSION, height: h };
}

/** The height of the page's content, independent of the iframe's own height. */
function contentHeight() {
  return document.documentElement.getBoundingClientRect().height;
}

/** Answers the parent's requests and reports each change of height to it. */
function listen() {
  let origin = null;
  let last = -1;
  const post = (force) => {
    const msg = sizeMessage(contentHeight());
    if (!force && msg.height === last) return;
    last = msg.height;
    window.parent.postMessage(msg, origin);
  };
  window.addEventListener('message', (event) => {
    const from = acceptRequest(event, window.parent, window);
    if (from === null || (origin !== null && from !== origin)) return;
    if (origin === null) {
      origin = from;
      document.documentElement.setAttribute('data-embed-sizing', '');
      new ResizeObserver(() => post(false)).observe(document.documentElement);
    }
    post(true);
  });
}

if (typeof window !== 'undefined' && typeof document !== 'undefined' && window.parent !== window) listen();
