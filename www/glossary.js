// The glossary: every metric and symbol the page shows, with its definition and unit, in one
// place. Table headers and control labels take their hover text (title) from it, and the
// glossary section (#glossary, a <details>) lists it. Sources: Shwe & Yamamoto (2017) eqs.
// (15)-(22), (31)-(35), (46), (65)-(68); src/metrics.rs (ΔG in the convention of the printed
// Table 2); docs/page.md.

/** Terms: key → {term, what, unit}. `what` says what it is and how it is computed. */
export const GLOSSARY = Object.freeze({
  dlAd: { term: 'δλ(Ad)', what: 'achieved-pole error: max_j |λ_j(A + BF) − p_j|, the farthest any closed-loop pole of the true robot (A, B) under the identified gain F lies from its desired pole p_j ∈ Λ, after sorting both lists as MATLAB does (eq. 65)', unit: 'none (a distance in the z-plane)' },
  dA: { term: 'ΔA', what: 'model error in A: ‖A − Â‖_F, the Frobenius norm of the difference between the true discrete A and the identified Â (eq. 66)', unit: 'mixed: entry (i, j) is in units of state i per unit of state j (1, s or 1/s); the norm adds them as numbers' },
  dB: { term: 'ΔB', what: 'model error in B: ‖B − B̂‖_F, the Frobenius norm of the difference between the true B and the identified B̂ (eq. 66)', unit: 'state units per volt (rad/V and rad/(s·V), mixed)' },
  dlA: { term: 'δλ(A)', what: 'model-pole error: max_j |λ_j(A) − λ_j(Â)|, the farthest an open-loop pole of the identified model lies from the true one, both sorted as MATLAB does (eq. 67)', unit: 'none (a distance in the z-plane)' },
  dG: { term: 'ΔG', what: 'impulse-response error over 10 steps: sqrt(Σ_{k=0}^{10} ‖g(k) − ĝ(k)‖_F²) with g(0) = 0, g(k) = A^{k−1}B/h, the convention of MATLAB\'s impulse that reproduces the printed Table 2 (eq. 68 as printed differs)', unit: 'state units per volt-second (mixed)' },
  rho: { term: 'ρ (closed loop)', what: 'spectral radius max |eig(A + BF)| of the true robot under a gain F: the closed loop is stable when ρ < 1, unstable when ρ ≥ 1', unit: 'none' },
  T: { term: 'T', what: 'the n × n nonsingular transformation the method identifies with F (eq. 15): T maps the robot\'s state to the coordinates of the target (Ad, Bd), and the model is Â = T⁻¹AdT − T⁻¹BdF, B̂ = T⁻¹Bd (eq. 22); cond(T) is its condition number', unit: 'none (mixed: target coordinates per state unit)' },
  regressor: { term: '[X0P2; U0]', what: 'the measured states x0(i) … x0(i+N−1) stacked over the applied inputs u0(i) … u0(i+N−1): the data the model is fitted to. Its rank must be n + m (every state and input direction excited) for the data to determine (Â, B̂)', unit: 'rank: a count (states in rad and rad/s, inputs in V)' },
  ratio46: { term: 'eq. (46) ratio', what: 'RMS(VΦ) / RMS(V): how much of the exciting signal v survives the prefilter Φ. Eq. (46) requires the prefiltered excitation not to vanish; a ratio near 0 means the prefilter removed the excitation and the solve is not determined', unit: 'none (a ratio; 1 means untouched)' },
  canonical: { term: 'canonical target', what: 'the target (Ad, Bd) in controllable canonical form: Ad = [0 I; −a_n … −a_1] with the characteristic polynomial of the desired poles Λ, Bd = e_n. It reproduces Table 2 best and is the default', unit: 'none' },
  nominal: { term: 'nominal target', what: 'the target Ad = Â_nom + B̂_nom F_nom, Bd = B̂_nom from the nominal (10 % uncertain) model, with F_nom placing Λ on it; then T ≈ I', unit: 'none' },
  M: { term: 'M', what: 'prefilter order: the length of the moving average Φ applied to the data before the solve (eqs. 31–35); M = 1 is no prefilter', unit: 'samples' },
  N: { term: 'N', what: 'length of the data window: the solver uses the samples i … i + N of the record', unit: 'samples (h = 0.1 s each by default)' },
  sigma: { term: 'σ', what: 'standard deviation of the Gaussian measurement noise added to one state (x0 = x + ε). The paper prints σ² = 10⁻³, 10⁻⁴, 10⁻⁴, but only reading these as σ reproduces Table 2', unit: 'the state\'s unit: rad or rad/s' },
  noiseScale: { term: 'Noise ×', what: 'a factor on every σ at once: 1 is the σ shown, 10 is ten times the noise', unit: 'none (a factor)' },
  lambda: { term: 'Λ', what: 'the desired closed-loop poles, inside the unit circle, complex ones in conjugate pairs: the eigenvalues the gain F is to place (eqs. 62–63)', unit: 'none (points of the z-plane)' },
});

/** "term: what. Unit: unit." for key `key`, or '' for an unknown key. */
export function definition(key) {
  const g = Object.hasOwn(GLOSSARY, key) ? GLOSSARY[key] : null;
  return g ? `${g.term}: ${g.what}. Unit: ${g.unit}.` : '';
}

/** The glossary key of a Table 2 metric (dlAd1 → dlAd), or '' for none. */
export function metricTerm(metric) {
  const key = String(metric).replace(/[12]$/, '');
  return Object.hasOwn(GLOSSARY, key) ? key : '';
}

/** Fills the glossary list `dl` (a <dl>) from GLOSSARY, through textContent only. */
export function renderGlossary(dl) {
  const items = [];
  for (const [key, g] of Object.entries(GLOSSARY)) {
    const dt = document.createElement('dt');
    dt.id = `gloss-${key}`;
    dt.textContent = g.term;
    const dd = document.createElement('dd');
    dd.dataset.term = key;
    dd.append(`${g.what}. `);
    const unit = document.createElement('span');
    unit.className = 'gloss-unit';
    unit.textContent = `Unit: ${g.unit}.`;
    dd.append(unit);
    items.push(dt, dd);
  }
  dl.replaceChildren(...items);
}

/** Sets the hover text of every element with a data-term attribute under `root`. */
export function applyTerms(root = document) {
  for (const e of root.querySelectorAll('[data-term]')) {
    if (e.closest('#glossary')) continue;
    const text = definition(e.dataset.term);
    if (text && e.title !== text) e.title = text;
  }
}

/** Renders the glossary and the hover texts, also of the noise grid's σ labels (built later). */
export function attachGlossary() {
  const dl = document.getElementById('glossary-list');
  if (dl) renderGlossary(dl);
  applyTerms();
  const grid = document.getElementById('noise-grid');
  const label = () => {
    for (const l of grid.querySelectorAll('label')) l.dataset.term = 'sigma';
    applyTerms(grid);
  };
  if (grid) {
    label();
    new MutationObserver(label).observe(grid, { childList: true });
  }
}
