// For the course page that embeds ddpp, optional: sizes each <iframe data-ddpp-autosize> to the
// height of the page inside it, so its panels show without an inner scroll bar. Include it after
// the iframe, from the ddpp host or a copy:
//   <script src="https://example.org/ddpp/www/embed-parent.js" defer></script>
// It asks the iframe for its size with a message posted to the iframe's origin only (taken from
// its src), and accepts an answer only from that iframe's window and origin, with exactly the
// keys {type: 'ddpp-embed', version: 1, height: integer in 0…20000}. Without it, the iframe
// keeps its height attribute. The page's side is www/embedsize.js.
(function () {
  'use strict';
  var MAX_HEIGHT = 20000;
  var seen = typeof WeakSet === 'function' ? new WeakSet() : null;

  /** The height in a valid answer, or null. */
  function acceptSize(data) {
    if (data === null || typeof data !== 'object' || Array.isArray(data)) return null;
    var proto = Object.getPrototypeOf(data);
    if (proto !== Object.prototype && proto !== null) return null;
    var keys = Object.keys(data);
    if (keys.length !== 3 || data.type !== 'ddpp-embed' || data.version !== 1) return null;
    if (!Object.prototype.hasOwnProperty.call(data, 'height')) return null;
    var h = data.height;
    return typeof h === 'number' && Math.floor(h) === h && h >= 0 && h <= MAX_HEIGHT ? h : null;
  }

  function attach(iframe) {
    if (!seen || seen.has(iframe)) return;
    seen.add(iframe);
    var origin;
    try {
      origin = new URL(iframe.getAttribute('src'), document.baseURI).origin;
    } catch (e) {
      return;
    }
    if (!/^https?:\/\//.test(origin)) return;
    function ask() {
      if (iframe.contentWindow) iframe.contentWindow.postMessage({ type: 'ddpp-embed', version: 1, request: 'size' }, origin);
    }
    window.addEventListener('message', function (event) {
      if (event.source !== iframe.contentWindow || event.origin !== origin) return;
      var h = acceptSize(event.data);
      if (h !== null) iframe.style.height = h + 'px';
    });
    iframe.addEventListener('load', ask);
    // If the page has loaded already: a document of another origin is there (contentDocument is
    // null), not the initial blank one of the course page's origin.
    if (iframe.contentDocument === null) ask();
  }

  function attachAll() {
    var frames = document.querySelectorAll('iframe[data-ddpp-autosize]');
    for (var i = 0; i < frames.length; i++) attach(frames[i]);
  }
  if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', attachAll);
  else attachAll();
})();
