// The page's tables: Table 2 metrics, pole values, identified matrices and diagnostics.

import { fmt, fmtComplex } from './format.js';
import { schema } from './schema.js';
import { own } from './wire.js';
import { definition, metricTerm } from './glossary.js';

/** "Subsystem 1 (θw, θb, θ̇w, θ̇b)": the title of subsystem `sub`, from the module's states. */
function subsystemTitle(sub) {
  const s = schema();
  return `Subsystem ${sub + 1} (${s.subsystems[sub].map((i) => s.states[i].name).join(', ')})`;
}

/** Attribute names el() may set: fixed names the code uses, never text from a user or a link. */
const ATTRIBUTE_NAME = /^(?:scope|colspan|rowspan|title|role|data-(?:col|metric|preset)|aria-(?:label|pressed|hidden))$/;

/**
 * Creates an element with optional class, text and attributes. Reads only own properties of
 * `opts`, sets text through textContent (never markup), and only allow-listed attribute names.
 */
export function el(tag, opts = {}, children = []) {
  const e = document.createElement(tag);
  const cls = own(opts, 'cls');
  const text = own(opts, 'text');
  const attrs = own(opts, 'attrs');
  if (cls) e.className = cls;
  if (text !== undefined) e.textContent = text;
  if (attrs) {
    for (const k of Object.keys(attrs)) {
      if (!ATTRIBUTE_NAME.test(k)) throw new Error(`el(): attribute "${k}" is not allowed`);
      e.setAttribute(k, String(attrs[k]));
    }
  }
  for (const c of children) e.append(c);
  return e;
}

/** Copies `source`'s attributes onto `target`, touching only those that differ. */
function syncAttributes(target, source) {
  for (const { name } of [...target.attributes]) if (!source.hasAttribute(name)) target.removeAttribute(name);
  for (const { name, value } of source.attributes) if (target.getAttribute(name) !== value) target.setAttribute(name, value);
}

/** Makes `parent`'s children equal to `children`, changing only what differs (keeps style and layout work small). */
export function setChildren(parent, children) {
  const old = [...parent.childNodes];
  const same = old.length === children.length && old.every((n, i) => n.nodeName === children[i].nodeName);
  if (!same) {
    parent.replaceChildren(...children);
    return;
  }
  old.forEach((n, i) => {
    const m = children[i];
    if (n.nodeType === Node.TEXT_NODE) {
      if (n.nodeValue !== m.nodeValue) n.nodeValue = m.nodeValue;
      return;
    }
    syncAttributes(n, m);
    setChildren(n, [...m.childNodes]);
  });
}

/** Solve labels in the order the result lists them (union over both subsystems). */
export function solveLabels(result) {
  const labels = [];
  for (const s of result.subsystems) for (const v of s.solves) if (!labels.includes(v.label)) labels.push(v.label);
  return labels;
}

/** Header text of a solve column ("TLS+PF (M = 6)"). */
function solveHeader(result, label) {
  const v = result.subsystems[0].solves.find((s) => s.label === label);
  return v && v.prefilterOrder > 1 ? `${label} (M = ${v.prefilterOrder})` : label;
}

/** A paper value as printed in Table 2 (0 is printed 0.0000). */
function paperText(x) {
  return x === 0 ? '0.0000' : String(x);
}

/** The largest modulus of a list of [re, im] poles. */
export function spectralRadius(poles) {
  return poles.reduce((r, p) => Math.max(r, Math.hypot(p[0], p[1])), 0);
}

/** Whether solve `label` of subsystem `sub` has an achieved closed loop that is unstable. */
export function isUnstable(result, sub, label) {
  return result.subsystems[sub]?.solves.find((s) => s.label === label)?.outcome?.verdict === 'unstable';
}

/** Every (subsystem, solve) whose identified gain does not stabilise the robot: [{sub, label, selected}]. */
export function unstableSolves(result) {
  const out = [];
  result.subsystems.forEach((sub, s) => {
    for (const v of sub.solves) if (v.outcome?.verdict === 'unstable') out.push({ sub: s, label: v.label, selected: v.label === result.selected });
  });
  return out;
}

/** "stable, ρ = 0.779" or "unstable, ρ = 3.42" (3 digits; the exact value is in the JSON), with the rig loop's ρ in rig mode ("…; rig: stable, ρ = 0.848"). */
export function stabilityText(radius, rigRadius) {
  const ideal = `${radius < 1 ? 'stable' : 'unstable'}, ρ = ${fmt(radius, 3)}`;
  if (rigRadius === undefined || rigRadius === null) return ideal;
  return `${ideal}; rig: ${rigRadius < 1 ? 'stable' : 'unstable'}, ρ = ${fmt(rigRadius, 3)}`;
}

/** The content of a stability cell: the text of stabilityText, one line per loop, each breaking only after its comma. */
function stabilityContent(radius, rigRadius) {
  const line = (prefix, r) => el('span', { cls: 'line' }, [`${prefix}${r < 1 ? 'stable' : 'unstable'}, `, el('span', { cls: 'nowrap', text: `ρ = ${fmt(r, 3)}` })]);
  const out = [line('', radius)];
  if (rigRadius !== undefined && rigRadius !== null) out.push(el('span', { cls: 'sr-only', text: '; ' }), line('rig: ', rigRadius));
  return out;
}

/** The header row of the metrics table. */
function metricsHeader(result, labels, paperColumn) {
  const tr = el('tr', {}, [el('th', { text: 'metric', attrs: { scope: 'col' } }), el('th', { text: '(initial)', attrs: { scope: 'col', 'data-col': 'initial' } })]);
  for (const label of labels) {
    const th = el('th', { attrs: { scope: 'col', 'data-col': label } }, [solveHeader(result, label)]);
    if (label === result.selected) {
      th.classList.add('selected');
      th.append(el('span', { cls: 'badge', text: 'selected' }));
    }
    const unstable = result.subsystems.map((_, s) => s).filter((s) => isUnstable(result, s, label));
    if (unstable.length) {
      th.classList.add('unstable');
      th.append(el('span', { cls: 'badge unstable', text: `unstable: sub. ${unstable.map((s) => s + 1).join(', ')}` }));
    }
    tr.append(th);
  }
  if (paperColumn) tr.append(el('th', { cls: 'paper', text: `paper ${paperColumn.label}`, attrs: { scope: 'col', 'data-col': 'paper' } }));
  return el('thead', {}, [tr]);
}

/** One metric cell (or, for a failed solve, the error cell spanning the subsystem's rows). */
function metricCell(result, row, label, first) {
  const solve = result.subsystems[row.sub].solves.find((s) => s.label === label);
  const selected = label === result.selected ? ' selected' : '';
  if (!solve) return el('td', { cls: `na${selected}`, text: '—', attrs: { 'data-col': label, 'data-metric': row.paper } });
  if (solve.outcome) {
    const v = solve.outcome.metrics[row.key];
    const unstable = solve.outcome.verdict === 'unstable' ? ' unstable' : '';
    return el('td', { cls: `num${selected}${unstable}`, text: fmt(v), attrs: { 'data-col': label, 'data-metric': row.paper, title: String(v) } });
  }
  if (!first) return null;
  return el('td', { cls: `failed${selected}`, text: solve.error ?? 'failed', attrs: { rowspan: '5', 'data-col': label, 'data-metric': `error-sub${row.sub + 1}` } });
}

/** The row that says, per solve, whether its gain stabilises subsystem `sub` of the true robot ("unstable, ρ = 3.420"). */
function stabilityRow(result, sub, labels, paperColumn) {
  const subsystem = result.subsystems[sub];
  const metric = `stability-sub${sub + 1}`;
  const [r0, rig0] = [spectralRadius(subsystem.initialPoles), subsystem.initialRigSpectralRadius];
  const initialUnstable = !(r0 < 1) || (rig0 !== undefined && rig0 !== null && !(rig0 < 1));
  const tr = el('tr', { cls: 'stability-row' }, [
    el('th', { text: `closed loop ${sub + 1}`, attrs: { scope: 'row', title: definition('rho') } }),
    el('td', { cls: `stability${initialUnstable ? ' unstable' : ''}`, attrs: { 'data-col': 'initial', 'data-metric': metric } }, stabilityContent(r0, rig0)),
  ]);
  for (const label of labels) {
    const solve = subsystem.solves.find((s) => s.label === label);
    const selected = label === result.selected ? ' selected' : '';
    const o = solve?.outcome;
    if (!o) {
      tr.append(el('td', { cls: `na${selected}`, text: '—', attrs: { 'data-col': label, 'data-metric': metric } }));
      continue;
    }
    const cls = `stability${selected}${o.verdict === 'unstable' ? ' unstable' : ''}`;
    tr.append(el('td', { cls, attrs: { 'data-col': label, 'data-metric': metric, title: stabilityText(o.spectralRadius, o.rigSpectralRadius) } }, stabilityContent(o.spectralRadius, o.rigSpectralRadius)));
  }
  if (paperColumn) tr.append(el('td', { cls: 'paper', text: '—', attrs: { 'data-col': 'paper', 'data-metric': metric } }));
  return tr;
}

/** Renders Table 2 for the current result: (initial), every solve, and the paper's column when a preset is active. */
export function renderMetrics(table, result, paperColumn) {
  const labels = solveLabels(result);
  const body = el('tbody');
  schema().table2.forEach((row, r) => {
    const first = r % 5 === 0;
    if (first) body.append(el('tr', { cls: 'group' }, [el('th', { text: subsystemTitle(row.sub), attrs: { colspan: String(labels.length + 2 + (paperColumn ? 1 : 0)), scope: 'colgroup' } })]));
    const init = result.subsystems[row.sub].initial[row.key];
    const tr = el('tr', {}, [
      el('th', { text: row.label, attrs: { scope: 'row', title: definition(metricTerm(row.paper)) } }),
      el('td', { cls: 'num', text: fmt(init), attrs: { 'data-col': 'initial', 'data-metric': row.paper, title: String(init) } }),
    ]);
    for (const label of labels) {
      const cell = metricCell(result, row, label, first);
      if (cell) tr.append(cell);
    }
    if (paperColumn) tr.append(el('td', { cls: 'num paper', text: paperText(paperColumn.values[row.paper]), attrs: { 'data-col': 'paper', 'data-metric': row.paper } }));
    body.append(tr);
    if (r % 5 === 4) body.append(stabilityRow(result, row.sub, labels, paperColumn));
  });
  setChildren(table, [metricsHeader(result, labels, paperColumn), body]);
}

/** Eigenvalues sorted as the metrics compare them: all-real by value, otherwise by modulus then angle. */
export function sortPoles(poles) {
  const real = poles.every((p) => p[1] === 0);
  const key = (p) => (real ? [p[0], 0] : [Math.hypot(p[0], p[1]), Math.atan2(p[1], p[0])]);
  return [...poles].sort((a, b) => {
    const ka = key(a);
    const kb = key(b);
    return ka[0] - kb[0] || ka[1] - kb[1];
  });
}

/** Renders the numbers behind the pole maps: desired, achieved (selected solve) and initial-gain poles. */
export function renderPoleTable(table, result) {
  const head = el('thead', {}, [el('tr', {}, [
    el('th', { text: '', attrs: { scope: 'col' } }),
    el('th', { text: '+ desired Λ', attrs: { scope: 'col' } }),
    el('th', { text: `• ${result.selected}: eig(A+BF)`, attrs: { scope: 'col' } }),
    el('th', { text: '× initial: eig(A+BF₀)', attrs: { scope: 'col' } }),
  ])]);
  const body = el('tbody');
  result.subsystems.forEach((sub, s) => {
    const sel = sub.solves.find((v) => v.label === result.selected);
    const achieved = sel?.outcome ? sortPoles(sel.outcome.closedLoopPoles) : [];
    const desired = sortPoles(sub.desiredPoles);
    const initial = sortPoles(sub.initialPoles);
    desired.forEach((p, j) => {
      body.append(el('tr', {}, [
        el('th', { text: j === 0 ? `Λ${s + 1}` : '', attrs: { scope: 'row' } }),
        el('td', { cls: 'num', text: fmtComplex(p) }),
        el('td', { cls: 'num', text: achieved[j] ? fmtComplex(achieved[j]) : (sel?.error ? 'failed' : '—') }),
        el('td', { cls: 'num', text: initial[j] ? fmtComplex(initial[j]) : '—' }),
      ]));
    });
  });
  setChildren(table, [head, body]);
}

/** A matrix (array of rows) as a bracketed table with a name. */
export function matrixElement(name, rows) {
  const t = el('table', { cls: 'matrix' });
  for (const r of rows) t.append(el('tr', {}, r.map((x) => el('td', { text: fmt(x), attrs: { title: String(x) } }))));
  return el('div', { cls: 'matrix-block' }, [el('span', { cls: 'matrix-name', text: `${name} =` }), t]);
}

/** Renders F, T, Â, B̂ of the selected solve for each subsystem. */
export function renderMatrices(container, result) {
  const blocks = result.subsystems.map((sub, s) => {
    const n = s + 1;
    const sel = sub.solves.find((v) => v.label === result.selected);
    const box = el('div', { cls: 'matrix-group' }, [el('h3', { text: subsystemTitle(s) })]);
    if (!sel?.outcome) {
      box.append(el('p', { cls: 'failed', text: `${result.selected} failed: ${sel?.error ?? 'no solve'}` }));
      return box;
    }
    const o = sel.outcome;
    box.append(el('div', { cls: 'matrix-row' }, [
      matrixElement(`F${n}`, o.f), matrixElement(`T${n}`, o.t), matrixElement(`Â${n}`, o.a), matrixElement(`B̂${n}`, o.b),
    ]));
    return box;
  });
  setChildren(container, blocks);
}

/** Diagnostic rows: label and a function of a solve outcome. */
const DIAG_ROWS = [
  { label: '2nd-smallest singular value of [Χ 𝒰]', get: (o) => o.diagnostics.singularValues.at(-2) },
  { label: 'smallest singular value of [Χ 𝒰]', get: (o) => o.diagnostics.singularValues.at(-1) },
  { label: 'cond(Χ)', get: (o) => o.diagnostics.conditionX },
  { label: 'cond(T)', term: 'T', get: (o) => o.diagnostics.conditionT },
  { label: 'equations × unknowns', get: (o) => `${o.diagnostics.equations} × ${o.diagnostics.unknowns}`, text: true },
  { label: 'rank [X0P2; U0] (n + m needed)', term: 'regressor', get: (o) => (o.diagnostics.informativity ? `${o.diagnostics.informativity.regressorRank} of ${o.diagnostics.informativity.regressorRankNeeded}` : undefined), text: true },
  { label: 'order of persistent excitation of u', get: (o) => (o.diagnostics.informativity ? `${o.diagnostics.informativity.excitationOrder} (depth ${o.diagnostics.informativity.excitationDepthTested})` : undefined), text: true },
];

/** Renders singular values, condition numbers and the eq. (46) ratio per subsystem and solve. */
export function renderDiagnostics(table, list, result) {
  const labels = solveLabels(result);
  const head = el('thead', {}, [el('tr', {}, [el('th', { text: '', attrs: { scope: 'col' } }), ...labels.map((l) => el('th', { cls: l === result.selected ? 'selected' : '', text: l, attrs: { scope: 'col' } }))])]);
  const body = el('tbody');
  result.subsystems.forEach((sub, s) => {
    body.append(el('tr', { cls: 'group' }, [el('th', { text: subsystemTitle(s), attrs: { colspan: String(labels.length + 1), scope: 'colgroup' } })]));
    for (const row of DIAG_ROWS) {
      const tr = el('tr', {}, [el('th', { text: row.label, attrs: row.term ? { scope: 'row', title: definition(row.term) } : { scope: 'row' } })]);
      for (const label of labels) {
        const o = sub.solves.find((v) => v.label === label)?.outcome;
        const v = o ? row.get(o) : undefined;
        tr.append(el('td', { cls: `num${label === result.selected ? ' selected' : ''}`, text: v === undefined ? '—' : row.text ? v : fmt(v) }));
      }
      body.append(tr);
    }
    body.append(el('tr', {}, [
      el('th', { text: 'eq. (46): RMS(VΦ) / RMS(V)', attrs: { scope: 'row', title: definition('ratio46') } }),
      el('td', { cls: 'num spanning', text: fmt(sub.excitationRatio, 3), attrs: { colspan: String(labels.length) } }),
    ]));
  });
  setChildren(table, [head, body]);
  const warnings = result.warnings.length ? result.warnings.map((w) => el('li', { cls: 'warning', text: `⚠ ${w}` })) : [el('li', { cls: 'ok', text: 'No warnings (eq. (46) satisfied).' })];
  setChildren(list, warnings);
}
