// Error messages in the page's own words (issue 15, item 5): the module and the form name a
// field by its configuration path ("experiment.window.length"); the page shows the label of
// its control instead ("Length N"). And an error whose rule involves the control the user just
// edited is shown there (N = 3 refused because M = 6 > N belongs at N, not at M).

import { byId } from './ui.js';
import { clone, getPath, setPath } from './paths.js';
import { isTrap } from './engine.js';

/** A dotted or indexed configuration path inside a message ("solver.prefilter.order", "experiment.noiseStd[2]"). */
const PATH = /\b[A-Za-z][A-Za-z0-9]*(?:\.[A-Za-z][A-Za-z0-9]*|\[\d+\])+/g;

/** The on-screen text of the label of control `id` (the visible one, not a screen-reader-only one), or ''. */
export function labelOf(id) {
  const labels = [...document.querySelectorAll('label')].filter((l) => l.htmlFor === id);
  const shown = labels.find((l) => !l.classList.contains('sr-only')) ?? labels[0];
  return (shown?.textContent ?? byId(id)?.getAttribute('aria-label') ?? '').trim();
}

/** "countsPerRevolution" → "counts per revolution". */
function words(segment) {
  return segment.replace(/\[\d+\]$/, '').replace(/([a-z0-9])([A-Z])/g, '$1 $2').toLowerCase();
}

/**
 * The words for `path`: the label of the control that edits it or a field it lies inside
 * (`fieldList`: [{id, path}]), else the words of its last part ("substeps"); null when `path` is
 * not a configuration path (its first part is no field's first part).
 */
function pathWords(path, fieldList) {
  const exact = fieldList.find((f) => f.path === path) ?? fieldList.find((f) => path.startsWith(`${f.path}.`) || path.startsWith(`${f.path}[`));
  const label = exact ? labelOf(exact.id) : '';
  if (label) return label;
  // A shortened path ("window.length" for experiment.window.length).
  const tail = fieldList.find((f) => f.path.endsWith(`.${path}`));
  const tailLabel = tail ? labelOf(tail.id) : '';
  if (tailLabel) return tailLabel;
  const roots = new Set(fieldList.map((f) => f.path.split(/[.[]/)[0]));
  const first = path.split(/[.[]/)[0];
  if (!roots.has(first) && !fieldList.some((f) => f.path.split('.').includes(first))) return null;
  return words(path.split('.').at(-1));
}

/** Words that can follow a field's name as the subject of a sentence ("Samples K is far too large"). */
const VERB = /^ (?:is|are|must|has|have|cannot|can|needs|should|was|does)\b/;

/**
 * `message` with every configuration path replaced by the on-screen label of its control; a
 * path that opens the message is followed by a colon unless a verb follows it ("Samples K must
 * be between 10 and 100000", but "Λ₁ (subsystem 1, 4 poles): pole 1.5 is not …").
 */
export function inWords(message, fieldList) {
  const text = String(message);
  return text.replace(PATH, (path, offset) => {
    const w = pathWords(path, fieldList);
    if (w === null) return path;
    const rest = text.slice(offset + path.length);
    return offset === 0 && rest.startsWith(' ') && !VERB.test(rest) ? `${w}:` : w;
  });
}

/**
 * Whether the edit of control `edited` is what makes `config` refused: with that control's value
 * put back to the one of `good` (the setting on screen), `validate` (the module's
 * validateConfig, which throws for a refused configuration) accepts it. A trap is rethrown.
 */
export function editCaused(edited, fieldList, config, good, validate) {
  const f = fieldList.find((x) => x.id === edited);
  if (!f || !good) return false;
  const before = getPath(good, f.path);
  if (before === undefined) return false;
  const trial = clone(config);
  setPath(trial, f.path, clone(before));
  try {
    validate(trial);
    return true;
  } catch (e) {
    if (isTrap(e)) throw e;
    return false;
  }
}

/** The message shown at the edited control `id` for a refusal of another field: "Length N = 3 is refused: …". */
export function atEdited(id, message) {
  const input = byId(id);
  const value = input && (input.type === 'number' || input.type === 'text') && input.value.trim() !== '' ? ` = ${input.value.trim()}` : '';
  return `${labelOf(id)}${value} is refused: ${message}`;
}
