// The plain-language reading under Table 2 (issue 15, item 5): a few sentences computed from the
// numbers the table shows (the same values, formatted as its cells are), so they change when the
// numbers change. Text through textContent only (tables.js el()).

import { fmt } from './format.js';
import { schema } from './schema.js';
import { el, setChildren } from './tables.js';

/** Whether a solve label is the conventional two-step baseline (LS model, then pole placement on it). */
const isTwoStep = (label) => label.startsWith('2-step');

/** "a", "a and b", "a, b and c". */
function list(items) {
  return items.length > 1 ? `${items.slice(0, -1).join(', ')} and ${items.at(-1)}` : items[0] ?? '';
}

/** How much larger `worse` is than `best`, in words: "3.2 times", null within 5 % (about the same), '' when no ratio applies (best 0). */
function factor(best, worse) {
  if (!(best > 0) || !Number.isFinite(worse / best)) return '';
  const r = worse / best;
  return r < 1.05 ? null : `${r < 10 ? r.toFixed(1) : Math.round(r)} times`;
}

/** The sentence on subsystem `sub`'s achieved-pole error δλ(Ad): the smallest, by how much, and the paper's best. */
function poleErrorSentence(result, sub) {
  const row = schema().table2.find((r) => r.sub === sub && r.paper === `dlAd${sub + 1}`);
  if (!row) return null;
  const values = result.subsystems[sub].solves
    .filter((s) => s.outcome && Number.isFinite(s.outcome.metrics[row.key]))
    .map((s) => ({ label: s.label, value: s.outcome.metrics[row.key] }))
    .sort((a, b) => a.value - b.value);
  if (values.length === 0) return `Subsystem ${sub + 1}: no solve succeeded, so there is no ${row.label} to compare.`;
  const [best, next] = values;
  const tied = values.filter((v) => fmt(v.value) === fmt(best.value)).map((v) => v.label);
  let text;
  if (tied.length > 1) text = `Subsystem ${sub + 1}: ${list(tied)} share the smallest ${row.label}, ${fmt(best.value)}.`;
  else {
    const by = next ? factor(best.value, next.value) : null;
    const than = !next ? '' : by ? `; the next, ${next.label}, is ${by} larger (${fmt(next.value)})`
      : by === '' ? `; the next, ${next.label}, is larger (${fmt(next.value)})` : `, about the same as ${next.label} (${fmt(next.value)})`;
    text = `Subsystem ${sub + 1}: ${best.label} has the smallest ${row.label}, ${fmt(best.value)}${than}.`;
  }
  const paper = values.filter((v) => schema().paperEstimators.includes(v.label.replace(/\+PF$/, '')));
  if (isTwoStep(best.label) && paper.length) text += ` Of the paper's estimators, ${paper[0].label} comes closest (${fmt(paper[0].value)}).`;
  // What the prefilter does to TLS here: the +PF column against the raw one.
  const raw = values.find((v) => v.label === 'TLS');
  const filtered = values.find((v) => v.label === 'TLS+PF');
  if (raw && filtered && fmt(raw.value) !== fmt(filtered.value)) {
    text += ` The prefilter ${filtered.value < raw.value ? 'lowers' : 'raises'} TLS's ${row.label} from ${fmt(raw.value)} to ${fmt(filtered.value)}.`;
  }
  return text;
}

/** The sentences under Table 2 for `result` of `config`. */
export function readingOf(result, config) {
  const out = [0, 1].filter((s) => result.subsystems[s]).map((s) => poleErrorSentence(result, s)).filter(Boolean);
  const labels = result.subsystems.flatMap((s) => s.solves.map((v) => v.label));
  if (labels.some(isTwoStep)) out.push('2-step (least squares for (A, B), then the poles placed on that model) is the conventional baseline, not in the paper; the paper\'s method computes F from the data directly.');
  const pf = config.solver.prefilter;
  if (labels.some((l) => l.endsWith('+PF'))) return out; // the +PF columns say what the prefilter does (above)
  if (!pf.enabled) out.push('The prefilter is off: every estimate uses the noisy record as measured, so the table has no +PF columns.');
  else if (pf.order === 1) out.push('M = 1: the prefilter averages over one sample, which leaves the record as it is, so the table has no +PF columns.');
  return out;
}

/** Writes the reading of `result` into `container` (one paragraph per sentence). */
export function renderReading(container, result, config) {
  setChildren(container, readingOf(result, config).map((t) => el('p', { text: t })));
}
