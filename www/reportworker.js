// The report's worker (a module Web Worker, one per report, started by report.js): loads the
// own-data module (pkg/ddpp_own.js), which holds the report builder (reportHtml: the run of the
// setting, its figures as SVG, Table 2, the diagnostics and, when asked, the validation), writes
// the HTML and posts it back: {ok: true, html} or {ok: false, message, field, trap}. The page's
// lab module stays as it is: the builder and the SVG drawing are not in it.

/** Posts a message to the page. */
function post(message) {
  self.postMessage(message);
}

const ready = import('../pkg/ddpp_own.js').then(async (mod) => {
  await mod.default();
  return mod;
});

self.addEventListener('message', async (event) => {
  try {
    const mod = await ready;
    post({ ok: true, html: mod.reportHtml(event.data) });
  } catch (e) {
    const trap = typeof WebAssembly !== 'undefined' && e instanceof WebAssembly.RuntimeError;
    post({ ok: false, message: String(e?.message ?? e), field: typeof e?.field === 'string' ? e.field : '', trap });
  }
});
self.addEventListener('messageerror', () => post({ ok: false, message: 'the request could not be read', field: '', trap: false }));
