// What changed with the last edit (issue 15, item 5): the selected solve's poles before the edit,
// which the pole maps draw as ghosts, and the Table 2 cells whose shown value differs from the
// one before the edit (class `changed`, a mark drawn by CSS, the old value in the cell's title).
// The first result after the page loads has nothing before it: no ghosts, no marks.

/** The selected solve's achieved closed-loop poles of each subsystem, flat `re, im` pairs. */
function selectedPoles(result) {
  return result.subsystems.map((sub) => {
    const o = sub.solves.find((v) => v.label === result.selected)?.outcome;
    return Float64Array.from((o?.closedLoopPoles ?? []).flat());
  });
}

/** The shown text of every Table 2 cell with a column and a metric, keyed `col|metric`. */
function cellTexts(table) {
  const out = new Map();
  for (const td of table.querySelectorAll('td[data-col][data-metric]')) out.set(`${td.dataset.col}|${td.dataset.metric}`, td.textContent);
  return out;
}

/**
 * The record of what the last edit changed.
 * @returns {{adopt: (before: object|null) => void, ghosts: (sub: number) => Float64Array, markTable: (table: HTMLTableElement) => number}}
 */
export function createChanges() {
  const NONE = new Float64Array(0);
  /** @type {Float64Array[]} */
  let ghosts = [];
  /** @type {Map<string, string>|null} the Table 2 texts of the result on screen */
  let shown = null;
  /** @type {Map<string, string>|null} the Table 2 texts of the result before the last edit */
  let before = null;
  return {
    /** A new result replaces `previous` (the one on screen, or null for the first): it becomes "before the edit". */
    adopt(previous) {
      ghosts = previous ? selectedPoles(previous) : [];
      before = previous ? shown : null;
    },
    /** The poles before the last edit of subsystem `sub` (empty: none). */
    ghosts: (sub) => ghosts[sub] ?? NONE,
    /** Marks the cells of the freshly rendered `table` whose text differs from before the edit; returns how many. */
    markTable(table) {
      shown = cellTexts(table);
      if (!before) return 0;
      let count = 0;
      for (const td of table.querySelectorAll('td[data-col][data-metric]')) {
        const old = before.get(`${td.dataset.col}|${td.dataset.metric}`);
        if (old === undefined || old === td.textContent) continue;
        td.classList.add('changed');
        td.title = `${td.title ? `${td.title}; ` : ''}changed from ${old}`;
        count += 1;
      }
      return count;
    },
  };
}
