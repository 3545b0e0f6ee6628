// Stale results (issue 15, item 5): while the setting in the controls is refused, the results
// on screen are of the last valid setting. They are dimmed (class `stale` on #results, see
// www/style.css) and a short note says so, until a valid setting runs.

import { byId } from './ui.js';

/** Dims the results and shows the note (`on`), or undims them and hides it. */
export function showStale(on) {
  const results = byId('results');
  if (results && results.classList.contains('stale') !== on) results.classList.toggle('stale', on);
  const note = byId('stale-note');
  if (note && note.hidden === on) note.hidden = !on;
}
