// "Download report": one self-contained HTML file of the setting on screen (the link that
// reproduces it, Table 2 with the paper's values, Figs. 2–5 as SVG, the diagnostics, and the
// Monte Carlo and the validation on the robot when they were run for this setting). The file is
// written by the same Rust function as `ddpp report` (src/figures/report.rs), in a worker of its
// own on the own-data module (reportworker.js), so the lab module carries none of it and the
// page stays responsive. Nothing is uploaded.

import { download } from './exports.js';

/**
 * The report request for the page's state: `host` gives {config, preset, montecarlo: {config,
 * summary} | null, validation: settings | null}. The link is the page's own address; Rust adds
 * the hash of the setting and checks the address.
 */
export function reportRequest(host) {
  const request = { config: host.config, link: `${location.origin}${location.pathname}${location.search}#` };
  if (host.preset) request.preset = host.preset;
  if (host.montecarlo) request.montecarlo = host.montecarlo;
  if (host.validation) request.validation = host.validation;
  return request;
}

/** Builds the report of `request` in a fresh worker; resolves to the HTML text, rejects with an Error (with `field` when the input is at fault). */
export function buildReport(request) {
  return new Promise((resolve, reject) => {
    let worker;
    try {
      worker = new Worker(new URL('./reportworker.js', import.meta.url), { type: 'module' });
    } catch (e) {
      reject(e);
      return;
    }
    const done = (fn, value) => {
      worker.terminate();
      fn(value);
    };
    worker.addEventListener('message', (event) => {
      const r = event.data;
      if (r && r.ok === true && typeof r.html === 'string') done(resolve, r.html);
      else {
        const e = new Error(typeof r?.message === 'string' ? r.message : 'the report could not be made');
        if (typeof r?.field === 'string' && r.field) e.field = r.field;
        done(reject, e);
      }
    });
    worker.addEventListener('error', (event) => {
      event.preventDefault?.();
      done(reject, new Error(`the report's module could not be loaded${event.message ? `: ${event.message}` : ''}`));
    });
    worker.postMessage(request);
  });
}

/** Builds the report and offers it as `ddpp-report.html`; `say(text, kind)` reports progress and errors. */
export async function exportReport(host, say) {
  say('Making the report…', 'info');
  try {
    const html = await buildReport(reportRequest(host));
    download(new Blob([html], { type: 'text/html' }), 'ddpp-report.html');
    say(`Report downloaded (${Math.ceil(html.length / 1024)} KB).`, 'info');
    return html;
  } catch (e) {
    say(`The report could not be made: ${e.message}`, 'error');
    return null;
  }
}
