// Plain-language readings of the studies (issue 15 item 5): sentences under the Monte Carlo and
// the sweeps, computed from the numbers of their summaries (the module's quantiles), and the
// setting a study ran at, for the sweep's heading, status line and exports. Pure functions of
// their arguments: no DOM, no module calls; the metric names come from schema() (its table2 rows).

import { schema } from './schema.js';
import { fmt } from './format.js';

/** A number for a sentence: 3 significant digits. */
const num = (x) => fmt(x, 3);

/** "δλ(Ad1)", "ΔA2": metric `k` of subsystem `sub` (0-based), as Table 2 names it (schema().table2). */
export function metricLabel(k, sub) {
  const key = schema().metrics[k]?.key;
  return schema().table2.find((r) => r.sub === sub && r.key === key)?.label ?? `metric ${k} of subsystem ${sub + 1}`;
}

/** What metric `k` is in words ("achieved-pole error"). */
function metricWhat(k) {
  return schema().metrics[k]?.what ?? '';
}

/** "1", "0.5", "2.5": a noise factor as the page shows it. */
function factor(x) {
  return Number.isFinite(x) ? String(Number(x.toPrecision(3))) : String(x);
}

/**
 * The setting a study ran at, from its configuration: {noiseScale, order (the prefilter order
 * M), prefilter (on or off), method (the selected estimator's name), excitation (random or
 * chirp), seeds {excitation, noise}}.
 */
export function settingOf(config) {
  const e = config?.experiment ?? {};
  const p = config?.solver?.prefilter ?? {};
  return {
    noiseScale: e.noiseScale,
    order: p.order,
    prefilter: Boolean(p.enabled),
    method: config?.solver?.method,
    excitation: e.excitation?.kind,
    seeds: { excitation: e.seeds?.excitation, noise: e.seeds?.noise },
  };
}

/** The label of an estimator's name (schema().estimators), or the name. */
function methodLabel(name) {
  return schema().estimators.find((m) => m.name === name)?.label ?? String(name ?? '');
}

/**
 * The sweep's setting in words: "M = 1 … 50 (50 values) × 100 seeds per point at noise × 1;
 * excitation and noise seed j for run j; the setting's M = 6 (prefilter on), TLS, random
 * excitation". `study`: {axis, values, seeds, config}.
 */
export function sweepSettingWords(study) {
  const s = settingOf(study.config);
  const values = study.values ?? [];
  const byM = study.axis === 'prefilterOrder';
  const range = byM ? `M = ${values[0]} … ${values.at(-1)}` : `noise × ${factor(values[0])} … ${factor(values.at(-1))}`;
  const at = byM ? ` at noise × ${factor(s.noiseScale)}` : ` at M = ${s.order} (prefilter ${s.prefilter ? 'on' : 'off'})`;
  const own = byM ? `the setting's M = ${s.order} (prefilter ${s.prefilter ? 'on' : 'off'})` : `the setting's noise × ${factor(s.noiseScale)}`;
  return `${range} (${values.length} values) × ${study.seeds} seeds per point${at}; excitation and noise seed j for run j (j = 0 … ${study.seeds - 1}); ${own}, estimator ${methodLabel(s.method)}, ${s.excitation ?? '?'} excitation`;
}

/** The Monte Carlo's setting in words: "200 seeds of the noise seed (excitation seed 1 fixed) at noise × 1, M = 6 (prefilter on), estimator TLS, random excitation". `study`: {seeds, vary, config}. */
export function monteCarloSettingWords(study) {
  const s = settingOf(study.config);
  const varied = study.vary === 'both' ? 'both seeds (excitation and noise seed j for run j)'
    : study.vary === 'excitation' ? `the excitation seed (noise seed ${s.seeds.noise} fixed)` : `the noise seed (excitation seed ${s.seeds.excitation} fixed)`;
  return `${study.seeds} seeds of ${varied} at noise × ${factor(s.noiseScale)}, M = ${s.order} (prefilter ${s.prefilter ? 'on' : 'off'}), estimator ${methodLabel(s.method)}, ${s.excitation ?? '?'} excitation`;
}

/** The quantiles of metric `k` of subsystem `sub` of the solve labelled `label` in a Monte Carlo summary, or null. */
function quantilesOf(summary, label, sub, k) {
  const q = summary?.solves?.find((s) => s.label === label)?.subsystems?.[sub]?.metrics?.[k];
  return q && Number.isFinite(q.median) ? q : null;
}

/** "3.2×" (large / small), or '' when no ratio applies (either is 0). */
function ratio(small, large) {
  return small > 0 && large > 0 ? `${num(large / small)}×` : '';
}

/**
 * The Monte Carlo's reading for metric `k`: per subsystem, which solve has the smallest median,
 * whether TLS beats LS over the seeds (medians, and whether their 10–90 % bands overlap), the
 * paper's TLS+PF against the conventional 2-step, and the spread of the best solve. Returns
 * [{sub, text}], one to four sentences per subsystem.
 */
export function monteCarloReading(summary, k = 0) {
  const out = [];
  if (!summary || !Array.isArray(summary.solves)) return out;
  const n = summary.seeds;
  for (const sub of [0, 1]) {
    const name = metricLabel(k, sub);
    const say = (text) => out.push({ sub, text });
    const ranked = summary.solves
      .map((s) => ({ label: String(s.label), q: quantilesOf(summary, s.label, sub, k) }))
      .filter((s) => s.q)
      .sort((a, b) => a.q.median - b.q.median);
    if (!ranked.length) {
      say(`Subsystem ${sub + 1}: every solve failed for every seed; there is nothing to compare.`);
      continue;
    }
    const best = ranked[0];
    // A median is over the seeds where that solve succeeded: say so when some failed.
    const of = (s) => (s.q.n < n ? ` (over the ${s.q.n} of ${n} seeds where it succeeded)` : '');
    say(`Subsystem ${sub + 1}: over the ${n} seeds, the smallest median ${name} (${metricWhat(k)}) is ${best.label}'s, ${num(best.q.median)}${of(best)}${ranked.length > 1 ? `; the largest is ${ranked.at(-1).label}'s, ${num(ranked.at(-1).q.median)}${of(ranked.at(-1))}` : ''}.`);
    const tls = quantilesOf(summary, 'TLS', sub, k);
    const ls = quantilesOf(summary, 'LS', sub, k);
    // medians that print the same are a tie in words, whatever their last bits
    if (tls && ls && num(tls.median) === num(ls.median)) {
      say(`TLS and LS have the same median ${name}, ${num(tls.median)}.`);
    } else if (tls && ls) {
      const [winner, loser, w, l] = tls.median < ls.median ? ['TLS', 'LS', tls, ls] : ['LS', 'TLS', ls, tls];
      const apart = w.p90 < l.p10;
      say(apart
        ? `${winner} beats ${loser} over the seeds: its median ${name} is ${num(w.median)} against ${num(l.median)}${ratio(w.median, l.median) ? ` (${ratio(w.median, l.median)} smaller)` : ''}, and its 10–90 % band (${num(w.p10)} … ${num(w.p90)}) lies wholly below ${loser}'s (${num(l.p10)} … ${num(l.p90)}).`
        : `${winner}'s median ${name} is below ${loser}'s (${num(w.median)} against ${num(l.median)}), but their 10–90 % bands overlap (${num(w.p10)} … ${num(w.p90)} and ${num(l.p10)} … ${num(l.p90)}): the spreads over the seeds are not apart.`);
    }
    const pf = quantilesOf(summary, 'TLS+PF', sub, k);
    const two = quantilesOf(summary, '2-step', sub, k);
    if (pf && two) {
      say(`2-step is the conventional baseline, not in the paper: its median ${name} is ${num(two.median)}, against ${num(pf.median)} for the paper's TLS+PF, which ${pf.median < two.median ? 'wins' : pf.median > two.median ? 'loses' : 'ties'} on subsystem ${sub + 1} here.`);
    }
    const q = best.q;
    if (q.p10 > 0 && q.p90 > 0) {
      say(`Spread: ${best.label}'s ${name} lies between ${num(q.p10)} and ${num(q.p90)} for 80 % of the seeds (a factor of ${num(q.p90 / q.p10)}; all seeds ${num(q.min)} … ${num(q.max)}): one run is one draw from this.`);
    }
  }
  return out;
}

/** The medians of metric `k` of subsystem `sub` of curve `label` at each point of a sweep (null where it failed). */
export function curveMedians(summary, label, sub, k = 0) {
  return (summary?.points ?? []).map((p) => {
    const m = p.curves?.find((c) => c.label === label)?.subsystems?.[sub]?.metrics?.[k]?.median;
    return Number.isFinite(m) ? m : null;
  });
}

/** The index of the smallest non-null entry (the first of equals), or -1. */
function argMin(xs) {
  let at = -1;
  xs.forEach((x, i) => {
    if (x !== null && (at < 0 || x < xs[at])) at = i;
  });
  return at;
}

/** "Best" in words: which value, which metric, which curve and which subsystem it means. */
export function bestWords(summary) {
  const best = summary?.best;
  if (best === undefined || best === null) return null;
  return `Best prefilter order for subsystem 1: M = ${Math.round(best)}, the smallest median ${metricLabel(0, 0)} (${metricWhat(0)}) of TLS+PF over ${summary.seeds} seeds per point.`;
}

/**
 * The sweep's reading, from the medians of δλ(Ad) (the achieved-pole error): for a prefilter
 * sweep, the best M of each subsystem and whether the prefilter helps or hurts at this noise,
 * and the setting's own M against the best; for a noise sweep, how TLS+PF's error grows and at
 * how many factors TLS beats LS. `setting`: settingOf() of the configuration it ran at. Returns
 * [text].
 */
export function sweepReading(summary, setting) {
  const out = [];
  const points = summary?.points ?? [];
  if (!points.length) return out;
  const values = points.map((p) => p.value);
  const noise = `noise × ${factor(setting?.noiseScale)}`;
  if (summary.axis === 'prefilterOrder') {
    for (const sub of [0, 1]) {
      const name = metricLabel(0, sub);
      const pf = curveMedians(summary, 'TLS+PF', sub);
      const tls = curveMedians(summary, 'TLS', sub);
      const at = argMin(pf);
      if (at < 0) {
        out.push(`Subsystem ${sub + 1}: TLS+PF failed at every M; there is no best order.`);
        continue;
      }
      const m = values[at];
      const head = `Subsystem ${sub + 1}: the smallest median ${name} of TLS+PF is at M = ${m} (${num(pf[at])})`;
      if (m === 1) {
        out.push(`${head}: best M = 1 means the prefilter hurts at this noise (${noise}): TLS with no prefilter does best, and every M > 1 gives a larger median.`);
      } else if (tls[at] !== null) {
        const helps = pf[at] < tls[at];
        out.push(`${head}, against ${num(tls[at])} for TLS without a prefilter (M = 1): ${helps ? `the prefilter helps at this noise (${noise})${ratio(pf[at], tls[at]) ? `, ${ratio(pf[at], tls[at])} smaller` : ''}` : `the prefilter does not help at this noise (${noise})`}.`);
      } else {
        out.push(`${head}.`);
      }
      const own = values.indexOf(setting?.order);
      if (setting?.prefilter && own >= 0 && own !== at && pf[own] !== null && pf[at] > 0) {
        out.push(`The setting's M = ${setting.order} gives ${num(pf[own])} on subsystem ${sub + 1}, ${num(pf[own] / pf[at])}× the best.`);
      }
    }
    return out;
  }
  for (const sub of [0, 1]) {
    const name = metricLabel(0, sub);
    const pf = curveMedians(summary, 'TLS+PF', sub);
    const first = pf.findIndex((x) => x !== null);
    const last = pf.findLastIndex((x) => x !== null);
    if (first >= 0 && last > first) {
      const grows = pf[last] > pf[first];
      out.push(`Subsystem ${sub + 1}: TLS+PF's median ${name} goes from ${num(pf[first])} at noise × ${factor(values[first])} to ${num(pf[last])} at × ${factor(values[last])}${grows && pf[first] > 0 ? ` (${num(pf[last] / pf[first])}× larger)` : ''}.`);
    }
    const tls = curveMedians(summary, 'TLS', sub);
    const ls = curveMedians(summary, 'LS', sub);
    const both = values.map((_, i) => (tls[i] !== null && ls[i] !== null ? tls[i] < ls[i] : null)).filter((x) => x !== null);
    if (both.length) {
      const wins = both.filter(Boolean).length;
      out.push(`TLS has a smaller median ${name} than LS at ${wins} of the ${both.length} noise factors${wins === both.length ? ': at every one' : wins === 0 ? ': at none' : ''}.`);
    }
  }
  return out;
}

/** CSV text of a sweep: its setting as '#' comment lines, then one row per value, curve and subsystem with the quantiles of every metric. */
export function sweepCsv(summary, settingWords) {
  const metrics = schema().metrics;
  const head = ['value', 'curve', 'subsystem', ...metrics.flatMap((m) => ['median', 'p10', 'p90'].map((q) => `${m.key}_${q}`)), 'failures', 'unstable'];
  const quote = (t) => (/[",\n]/.test(t) ? `"${t.replace(/"/g, '""')}"` : t);
  const lines = [
    `# ddpp sweep of ${summary.axis === 'prefilterOrder' ? 'the prefilter order M' : 'the noise factor'}: ${settingWords}`,
    `# ${bestWords(summary) ?? 'no best order (a noise sweep)'}`,
    head.join(','),
  ];
  for (const p of summary.points ?? []) {
    for (const c of p.curves ?? []) {
      (c.subsystems ?? []).forEach((s, sub) => {
        const cells = metrics.flatMap((_, k) => {
          const q = s.metrics?.[k];
          return q ? [q.median, q.p10, q.p90].map(String) : ['', '', ''];
        });
        lines.push([String(p.value), quote(String(c.label)), String(sub + 1), ...cells, String(s.failures ?? 0), String(s.unstable ?? 0)].join(','));
      });
    }
  }
  return `${lines.join('\n')}\n`;
}
