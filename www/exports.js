// Exports from the page: each figure as PNG (its canvas, at the device-pixel ratio) or SVG (the
// same Rust drawing code through plotters' SVG backend), the record as CSV and the whole result
// as JSON (the CLI's `ddpp run` shape). Everything is made in the page; nothing is uploaded.

import { drawn } from './figures.js';

/** Offers `blob` as a download named `name`. */
export function download(blob, name) {
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  a.rel = 'noopener';
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

/** The file stem of a figure canvas ("ddpp-fig5-poles-sub1"). */
export function figureName(canvas) {
  const d = drawn.get(canvas);
  if (!d) return 'ddpp-figure';
  const names = { poles: 'fig5-poles-sub', noise: 'fig2-noise-', excitation: 'fig3-excitation-v', state: 'fig4-state-' };
  const n = d.kind === 'poles' || d.kind === 'excitation' ? d.index + 1 : d.index;
  return `ddpp-${names[d.kind] ?? d.kind}${n}`;
}

/** Exports a figure canvas as PNG. */
export function exportPng(canvas) {
  return new Promise((resolve) => {
    canvas.toBlob((blob) => {
      if (blob) download(blob, `${figureName(canvas)}.png`);
      resolve(Boolean(blob));
    }, 'image/png');
  });
}

/** Exports a figure canvas as SVG, drawn again by the module at the canvas's CSS size. */
export function exportSvg(lab, canvas) {
  const d = drawn.get(canvas);
  if (!d) return false;
  const svg = lab.panelSvg(d.kind, d.index, Math.round(canvas.clientWidth), Math.round(canvas.clientHeight), Boolean(d.zoom));
  download(new Blob([svg], { type: 'image/svg+xml' }), `${figureName(canvas)}.svg`);
  return true;
}

/** Exports the record (time, states, measured states, inputs, excitation, noise) as CSV. */
export function exportCsv(lab) {
  download(new Blob([lab.csv()], { type: 'text/csv' }), 'ddpp-record.csv');
}

/** Exports the whole result as JSON (the CLI's `ddpp run` shape). */
export function exportJson(lab) {
  download(new Blob([lab.resultJson()], { type: 'application/json' }), 'ddpp-result.json');
}
