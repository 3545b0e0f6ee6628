// Number, complex-number and matrix formatting shared by the tables and the form.

/** A number with 4 significant digits, switching to exponent notation for very small or large values. */
export function fmt(x, digits = 4) {
  if (x === null || x === undefined || Number.isNaN(x)) return 'NaN';
  if (!Number.isFinite(x)) return x > 0 ? '∞' : '−∞';
  if (x === 0) return '0';
  const a = Math.abs(x);
  if (a >= 1e5 || a < 1e-3) return x.toExponential(digits - 2).replace('e+', 'e');
  return x.toPrecision(digits);
}

/** A complex number [re, im] as "0.3000+0.2000i" (or a real number). */
export function fmtComplex([re, im], digits = 4) {
  if (im === 0) return fmt(re, digits);
  return `${fmt(re, digits)}${im < 0 ? '−' : '+'}${fmt(Math.abs(im), digits)}i`;
}

/** A pole as typed in the pole fields (full precision, ASCII): "0.5", "0.3+0.2i". */
export function poleText(p) {
  if (typeof p === 'number') return String(p);
  const [re, im] = p;
  if (im === 0) return String(re);
  return `${re}${im < 0 ? '-' : '+'}${Math.abs(im)}i`;
}

/** A row of numbers as text for an input ("1.5216, 124.181"). */
export function vectorText(v) {
  return v.map((x) => String(x)).join(', ');
}

/** A matrix (array of rows) as text for a textarea, one row per line. */
export function matrixText(rows) {
  return rows.map((r) => r.map((x) => String(x)).join(' ')).join('\n');
}
