//! Controller design on a model: discrete LQR, pole placement, the controllable canonical pair,
//! and validation and parsing of pole sets; the paper's LQR design step on the robot
//! ([`lqr_design`]).

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Num, Result, Sig};
use crate::linalg::{eigenvalues, poly_from_roots, svd, C64};
#[cfg(test)]
use crate::linalg::matlab_sort;

mod lqr;
pub use lqr::{lqr_design, LqrDesign, LqrWeights, Subsystems};

/// A pole as written in JSON: a real number, or `[re, im]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Pole {
    /// A real pole.
    Real(f64),
    /// A complex pole `[re, im]`.
    Complex([f64; 2]),
}

impl<'de> Deserialize<'de> for Pole {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct PoleVisitor;
        impl<'de> serde::de::Visitor<'de> for PoleVisitor {
            type Value = Pole;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a pole: a number, or [re, im] for a complex one")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> std::result::Result<Pole, E> {
                Ok(Pole::Real(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> std::result::Result<Pole, E> {
                Ok(Pole::Real(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> std::result::Result<Pole, E> {
                Ok(Pole::Real(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Pole, A::Error> {
                let re: f64 = seq.next_element()?.ok_or_else(|| serde::de::Error::invalid_length(0, &self))?;
                let im: f64 = seq.next_element()?.ok_or_else(|| serde::de::Error::invalid_length(1, &self))?;
                if seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                    return Err(serde::de::Error::invalid_length(3, &self));
                }
                Ok(Pole::Complex([re, im]))
            }
        }
        d.deserialize_any(PoleVisitor)
    }
}

impl Pole {
    /// As a complex number.
    pub fn to_complex(self) -> C64 {
        match self {
            Pole::Real(x) => C64::new(x, 0.0),
            Pole::Complex([re, im]) => C64::new(re, im),
        }
    }

    /// From a complex number (real when the imaginary part is exactly zero).
    pub fn from_complex(z: C64) -> Self {
        if z.im == 0.0 {
            Pole::Real(z.re)
        } else {
            Pole::Complex([z.re, z.im])
        }
    }
}

/// Checks a desired pole set: exactly `n` finite poles, strictly inside the unit circle,
/// closed under complex conjugation (to 1e-9).
///
/// # Errors
/// [`Error::Invalid`] naming `field` and the offending pole.
pub fn validate_poles(poles: &[C64], n: usize, field: &str) -> Result<()> {
    if poles.len() != n {
        return Err(Error::invalid(field, format!("must list exactly {n} poles (got {})", poles.len())));
    }
    for p in poles {
        if !(p.re.is_finite() && p.im.is_finite()) {
            return Err(Error::invalid(field, format!("contains a non-finite pole ({})", format_complex(*p))));
        }
        if p.norm() >= 1.0 {
            return Err(Error::invalid(
                field,
                format!("pole {} is not strictly inside the unit circle (|p| = {})", format_complex(*p), Sig(p.norm(), 6)),
            ));
        }
    }
    let mut used = vec![false; poles.len()];
    for (i, p) in poles.iter().enumerate() {
        if p.im == 0.0 || used[i] {
            continue;
        }
        let partner = (0..poles.len()).find(|&j| {
            j != i && !used[j] && (poles[j] - p.conj()).norm() <= 1e-9 * (1.0 + p.norm())
        });
        match partner {
            Some(j) => {
                used[i] = true;
                used[j] = true;
            }
            None => {
                return Err(Error::invalid(
                    field,
                    format!("is not self-conjugate: {} has no partner {}", format_complex(*p), format_complex(p.conj())),
                ))
            }
        }
    }
    Ok(())
}

/// Largest damping ratio ζ that [`damped_pair`] takes.
pub const MAX_DAMPING: f64 = 10.0;

/// Settling time (2 %) of a second-order mode, in time constants 1/(ζωn): ts = 4/(ζωn).
pub const SETTLING_TIME_CONSTANTS: f64 = 4.0;

/// A pair of desired poles given as a continuous second-order mode, and where it lands in z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedPair {
    /// s = −ζωn ± jωn√(1−ζ²) (ζ < 1), or the two real roots −ζωn ± ωn√(ζ²−1) (ζ ≥ 1); upper first.
    pub s: [C64; 2],
    /// z = exp(sT), the same order.
    pub z: [C64; 2],
    /// ωn (rad/s), given or from the settling time ts as 4/(ζ ts).
    pub wn: f64,
}

/// The desired discrete pole pair of the mode with damping ratio `zeta` and natural frequency
/// `wn` (rad/s), or settling time `settling` (s, 2 %: ωn = 4/(ζ ts)) when `wn` is `None`, for the
/// sampling period `period` (s): z = exp(sT). The damped frequency must stay below the Nyquist
/// frequency π/T (else z aliases a slower mode).
///
/// # Errors
/// [`Error::Invalid`] naming `damping.zeta`, `damping.wn`, `damping.settling` or
/// `samplingPeriod` with the bad value.
pub fn damped_pair(zeta: f64, wn: Option<f64>, settling: Option<f64>, period: f64) -> Result<DampedPair> {
    if !(period.is_finite() && period > 0.0) {
        return Err(Error::invalid("samplingPeriod", format!("must be a positive time in s (got {})", Num(period))));
    }
    if !(zeta.is_finite() && zeta > 0.0 && zeta <= MAX_DAMPING) {
        return Err(Error::invalid("damping.zeta", format!("must be above 0 and at most {} (got {})", Num(MAX_DAMPING), Num(zeta))));
    }
    let (wn, field) = match (wn, settling) {
        (Some(w), _) => (w, "damping.wn"),
        (None, Some(ts)) => {
            if !(ts.is_finite() && ts > 0.0) {
                return Err(Error::invalid("damping.settling", format!("must be a positive time in s (got {})", Num(ts))));
            }
            (SETTLING_TIME_CONSTANTS / (zeta * ts), "damping.settling")
        }
        (None, None) => return Err(Error::invalid("damping.wn", "is missing: give ωn or the settling time")),
    };
    let got = match settling.filter(|_| field == "damping.settling") {
        Some(ts) => format!("got ts = {} s, so ωn = {}/(ζ·ts) = {} rad/s", Num(ts), Num(SETTLING_TIME_CONSTANTS), Sig(wn, 4)),
        None => format!("got ωn = {}", Num(wn)),
    };
    if !(wn.is_finite() && wn > 0.0) {
        return Err(Error::invalid(field, format!("must give a positive finite ωn in rad/s ({got})")));
    }
    let nyquist = std::f64::consts::PI / period;
    let s = if zeta < 1.0 {
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        if wd >= nyquist {
            return Err(Error::invalid(field, format!("gives a damped frequency ωn√(1−ζ²) = {} rad/s at or above the Nyquist frequency π/T = {} rad/s ({got})", Sig(wd, 4), Sig(nyquist, 4))));
        }
        [C64::new(-zeta * wn, wd), C64::new(-zeta * wn, -wd)]
    } else {
        let d = wn * (zeta * zeta - 1.0).sqrt();
        [C64::new(-zeta * wn + d, 0.0), C64::new(-zeta * wn - d, 0.0)]
    };
    let upper = (s[0] * period).exp();
    // the conjugate exactly, so that the pole list stays self-conjugate to the last bit
    let z = if zeta < 1.0 { [upper, upper.conj()] } else { [upper, (s[1] * period).exp()] };
    if upper.norm() >= 1.0 || upper.norm().is_nan() {
        return Err(Error::invalid(field, format!("is too slow for T = {} s: |z| rounds to 1 ({got})", Num(period))));
    }
    Ok(DampedPair { s, z, wn })
}

/// Formats a complex number as the page and CLI accept it back (`0.3+0.2i`, `0.5`).
pub fn format_complex(z: C64) -> String {
    if z.im == 0.0 {
        format!("{}", Num(z.re))
    } else if z.im > 0.0 {
        format!("{}+{}i", Num(z.re), Num(z.im))
    } else {
        format!("{}-{}i", Num(z.re), Num(-z.im))
    }
}

/// Parses a pole list typed by a user: comma-, semicolon- or newline-separated numbers, complex
/// ones as `a+bi`, `a-bi`, `bi` (`j` is accepted for `i`), e.g. `0.5253, 0.5745, 0.763, 6.04e-5`
/// or `0.3+0.2i, 0.3-0.2i`.
///
/// # Errors
/// [`Error::Invalid`] naming `field` and the text that is not a number.
pub fn parse_poles(text: &str, field: &str) -> Result<Vec<C64>> {
    let mut out = Vec::new();
    for token in text.split([',', ';', '\n']) {
        let t: String = token.chars().filter(|c| !c.is_whitespace()).collect();
        if t.is_empty() {
            continue;
        }
        out.push(parse_complex(&t).ok_or_else(|| Error::invalid(field, format!("has \"{}\", which is not a number", token.trim())))?);
    }
    if out.is_empty() {
        return Err(Error::invalid(field, "is empty: enter the poles separated by commas"));
    }
    Ok(out)
}

fn parse_real(s: &str) -> Option<f64> {
    let v: f64 = s.parse().ok()?;
    v.is_finite().then_some(v)
}

fn parse_complex(t: &str) -> Option<C64> {
    let lower = t.to_ascii_lowercase();
    let Some(body) = lower.strip_suffix('i').or_else(|| lower.strip_suffix('j')) else {
        return parse_real(&lower).map(|x| C64::new(x, 0.0));
    };
    // Split at the last sign that is not at the start and not part of an exponent.
    let bytes = body.as_bytes();
    let mut split = None;
    for k in (1..bytes.len()).rev() {
        if (bytes[k] == b'+' || bytes[k] == b'-') && bytes[k - 1] != b'e' {
            split = Some(k);
            break;
        }
    }
    let imag = |s: &str| -> Option<f64> {
        match s {
            "" | "+" => Some(1.0),
            "-" => Some(-1.0),
            _ => parse_real(s),
        }
    };
    match split {
        Some(k) => Some(C64::new(parse_real(&body[..k])?, imag(&body[k..])?)),
        None => Some(C64::new(0.0, imag(body)?)),
    }
}

/// Controllability matrix `[B, AB, …, A^{n−1}B]` (`ctrb`).
pub fn controllability_matrix(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let m = b.ncols();
    let mut c = DMatrix::zeros(n, n * m);
    let mut block = b.clone();
    for k in 0..n {
        c.view_mut((0, k * m), (n, m)).copy_from(&block);
        block = a * block;
    }
    c
}

/// True when `(a, b)` is controllable: the controllability matrix has full rank to 1e-12
/// relative.
pub fn is_controllable(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<bool> {
    let c = controllability_matrix(a, b);
    let s = svd(&c)?.s;
    let n = a.nrows();
    Ok(s.len() >= n && s[n - 1] > 1e-12 * s[0])
}

/// The controllable canonical pair with eigenvalues `poles`:
/// `Ad = [0 I; −a_n … −a_1]`, `Bd = e_n`, where `z^n + a_1 z^{n−1} + … + a_n = Π (z − p_j)`
/// (the default target of eq. (7); docs/paper.md, "Known errors in the paper, and the readings used here", explains why it reproduces Table 2 best).
pub fn canonical_pair(poles: &[C64]) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = poles.len();
    let c = poly_from_roots(poles);
    let ad = DMatrix::from_fn(n, n, |i, j| {
        if i + 1 < n {
            if j == i + 1 {
                1.0
            } else {
                0.0
            }
        } else {
            -c[n - j]
        }
    });
    let mut bd = DMatrix::zeros(n, 1);
    bd[(n - 1, 0)] = 1.0;
    (ad, bd)
}

/// `φ(M) = M^n + c_1 M^{n−1} + … + c_n I` for the monic coefficients `[1, c_1, …, c_n]`, by
/// Horner's rule.
pub fn polynomial_of_matrix(coeffs: &[f64], m: &DMatrix<f64>) -> DMatrix<f64> {
    let n = m.nrows();
    let mut phi = DMatrix::<f64>::zeros(n, n);
    for &ck in coeffs {
        phi = m * phi + DMatrix::<f64>::identity(n, n) * ck;
    }
    phi
}

/// Relative Cayley–Hamilton residual `‖φ(M)‖_F / Σ_k |c_k| ‖M‖_F^{n−k}` of a desired
/// characteristic polynomial `φ` (coefficients `[1, c_1, …, c_n]`) at `M`.
///
/// For a cyclic `M` (every single-input closed loop `A + bf` with `(A, b)` controllable is),
/// `φ(M) = 0` exactly when `φ` is the characteristic polynomial of `M`, whatever the
/// multiplicities of its roots. This is a backward-error test: unlike a comparison of
/// eigenvalues it does not fail for a k-fold root, whose computed eigenvalues scatter by
/// `ε^{1/k}` (deadbeat poles `0, 0, 0, 0` are the textbook case).
pub fn characteristic_residual(coeffs: &[f64], m: &DMatrix<f64>) -> f64 {
    let norm = m.norm();
    let n = coeffs.len().saturating_sub(1);
    let scale: f64 = coeffs.iter().enumerate().map(|(k, c)| c.abs() * norm.powi((n - k) as i32)).sum();
    let r = polynomial_of_matrix(coeffs, m).norm();
    if scale > 0.0 {
        r / scale
    } else {
        r
    }
}

/// Tolerance on [`characteristic_residual`] for a placement to count as done.
pub const PLACEMENT_TOLERANCE: f64 = 1e-9;

/// State feedback `F` placing the eigenvalues of `a + b F` at `poles` (single input, Ackermann's
/// formula `F = −e_nᵀ C⁻¹ φ(A)` with `C` the controllability matrix and `φ` the desired
/// characteristic polynomial).
///
/// The result is checked by the Cayley–Hamilton residual of `φ` at `a + b F`
/// ([`characteristic_residual`] ≤ [`PLACEMENT_TOLERANCE`]), which accepts repeated poles
/// (deadbeat control) that an eigenvalue comparison would refuse.
///
/// # Errors
/// [`Error::NotSupported`] for more than one input (see [`place_multi`]); [`Error::NoSolution`]
/// when `(a, b)` is not controllable or the placement is too ill-conditioned to meet the check.
///
/// ## Reference
/// J. Ackermann, "Der Entwurf linearer Regelungssysteme im Zustandsraum",
/// Regelungstechnik 20 (1972) \[Ack72\].
pub fn place(a: &DMatrix<f64>, b: &DMatrix<f64>, poles: &[C64]) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    if b.ncols() != 1 {
        return Err(Error::NotSupported(format!(
            "pole placement on a model is implemented for one input only (got {} inputs); give the target (Ad, Bd) explicitly",
            b.ncols()
        )));
    }
    if poles.len() != n {
        return Err(Error::Internal("place: pole count differs from the state dimension".into()));
    }
    if !is_controllable(a, b)? {
        return Err(Error::NoSolution("the model is not controllable: its poles cannot be placed".into()));
    }
    let c = controllability_matrix(a, b);
    let coeffs = poly_from_roots(poles);
    let phi = polynomial_of_matrix(&coeffs, a);
    let mut en = DMatrix::zeros(1, n);
    en[(0, n - 1)] = 1.0;
    // Solve Cᵀ y = e_n, then F = −yᵀ φ(A).
    let y = crate::linalg::solve(&c.transpose(), &en.transpose(), "the controllability matrix")?;
    let f = -(y.transpose() * phi);
    let residual = characteristic_residual(&coeffs, &(a + b * &f));
    if residual.is_nan() || residual > PLACEMENT_TOLERANCE {
        return Err(Error::NoSolution(format!(
            "pole placement is ill-conditioned: the placed closed loop misses the desired characteristic polynomial (relative residual {})",
            Sig(residual, 3)
        )));
    }
    Ok(f)
}

/// State feedback `F` (m × n) placing the eigenvalues of `a + b F` at `poles`, for any number
/// of inputs, including plants that no single input controls (each column of `b` alone leaves
/// `(a, b_j)` uncontrollable, as in the four-tank process) and plants whose `a` is not cyclic.
///
/// - One input: [`place`] (Ackermann's formula; the gain is unique).
/// - Several inputs: the robust method of Kautsky, Nichols & Van Dooren ([`place_robust`]),
///   which uses the freedom of several inputs to make the closed-loop eigenvector matrix well
///   conditioned, and so keeps the gain small and the closed loop insensitive. Its result passes
///   a Bauer–Fike certificate on the achieved poles.
/// - When that method cannot apply (a pole repeated more often than `b` has independent
///   columns: the closed loop then cannot be diagonalisable) or fails its certificate,
///   Heymann's reduction to one input: `F = K0 + g f` with `(a + b K0, b g)` controllable and
///   `f` from [`place`]. The candidates are the unit vectors and fixed pseudo-random `g`
///   (seeded, so the result is reproducible), without and with pre-feedbacks `K0` (see
///   `place_heymann` in the source); every candidate is checked by the Cayley–Hamilton residual
///   of [`place`] and by [`characteristic_backward_error`], and the passing one with the
///   smallest `‖F‖_F` is returned (a random `g` alone gave the four-tank process a gain of norm
///   2.8e4 where the robust method needs 14).
///
/// # Errors
/// [`Error::Invalid`] for a pole set that is not self-conjugate; [`Error::NoSolution`] when
/// `(a, b)` is not controllable or no method meets its check (the message gives both checks).
///
/// ## Reference
/// J. Kautsky, N. K. Nichols, P. Van Dooren, "Robust pole assignment in linear state
/// feedback", Int. J. Control 41 (1985) 1129–1155 \[KNV85\]; M. Heymann, "Comments on pole
/// assignment in multi-input controllable linear systems", IEEE Trans. Automatic Control 13
/// (1968) 748–749 \[Hey68\].
pub fn place_multi(a: &DMatrix<f64>, b: &DMatrix<f64>, poles: &[C64]) -> Result<DMatrix<f64>> {
    let m = b.ncols();
    if m == 1 {
        return place(a, b, poles);
    }
    if poles.len() != a.nrows() {
        return Err(Error::Internal("place_multi: pole count differs from the state dimension".into()));
    }
    if !is_controllable(a, b)? {
        return Err(Error::NoSolution("the model is not controllable: its poles cannot be placed".into()));
    }
    let robust = match place_robust(a, b, poles) {
        Ok(p) => return Ok(p.f),
        Err(e @ Error::Invalid { .. }) => return Err(e),
        Err(e) => e,
    };
    place_heymann(a, b, poles).map_err(|heymann| {
        Error::NoSolution(format!("pole placement failed: the robust method: {robust}; Heymann's reduction to one input: {heymann}"))
    })
}

/// `n` points `radius · e^{iπ(2j+1)/n}` on a circle, as exact conjugate pairs (and `−radius`
/// for odd `n`).
fn circle(n: usize, radius: f64) -> Vec<C64> {
    let mut out = Vec::with_capacity(n);
    for j in 0..n / 2 {
        let z = C64::from_polar(radius, std::f64::consts::PI * (2 * j + 1) as f64 / n as f64);
        out.push(z);
        out.push(z.conj());
    }
    if n % 2 == 1 {
        out.push(C64::new(-radius, 0.0));
    }
    out
}

/// Heymann's reduction to one input (the fallback of [`place_multi`]): `F = K0 + g f`, the
/// smallest-norm gain among the candidates that pass both checks.
///
/// Candidates: `K0 = 0` with the unit vectors and fixed pseudo-random `g`; then pre-feedbacks
/// `K0` from [`place_robust`] that put the poles on circles of radius 0.5 and 0.9 (the
/// single-input pair `(A + BK0, Bg)` then has a well-conditioned Krylov matrix, which is what
/// the accuracy of Ackermann's formula depends on: measured on a 7-state, 3-input plant with a
/// pole repeated four times, the simple poles came out within 1e-11 instead of 5e-6 with the
/// random pre-feedbacks alone); then, if none passed, fixed pseudo-random `K0` (a non-cyclic
/// plant needs a pre-feedback). Checks: the Cayley–Hamilton residual of [`place`] (valid: the
/// closed loop of a controllable single-input pair is cyclic), and, because that residual is
/// normalised by `‖A + BF‖^n` and so lenient for a large gain, the backward error
/// [`characteristic_backward_error`] ≤ [`PLACEMENT_TOLERANCE`].
fn place_heymann(a: &DMatrix<f64>, b: &DMatrix<f64>, poles: &[C64]) -> Result<DMatrix<f64>> {
    let (n, m) = (a.nrows(), b.ncols());
    let coeffs = poly_from_roots(poles);
    let mut rng = crate::rng::Rng::new(0x5EED_0F4E);
    let mut directions: Vec<DMatrix<f64>> = (0..m).map(|i| DMatrix::from_fn(m, 1, |r, _| if r == i { 1.0 } else { 0.0 })).collect();
    directions.extend((0..8).map(|_| DMatrix::from_fn(m, 1, |_, _| 2.0 * rng.uniform() - 1.0)));
    let mut prefeedbacks = vec![DMatrix::zeros(m, n)];
    for radius in [0.5, 0.9] {
        if let Ok(p) = place_robust(a, b, &circle(n, radius)) {
            prefeedbacks.push(p.f);
        }
    }
    let mut best: Option<(f64, DMatrix<f64>)> = None;
    let mut last = None;
    let mut consider = |k0: &DMatrix<f64>, g: &DMatrix<f64>, best: &mut Option<(f64, DMatrix<f64>)>| {
        let a0 = a + b * k0;
        match place(&a0, &(b * g), poles) {
            Ok(f) => {
                let full = k0 + g * f;
                let closed = a + b * &full;
                let residual = characteristic_residual(&coeffs, &closed);
                let backward = characteristic_backward_error(&coeffs, &closed);
                let norm = full.norm();
                if residual <= PLACEMENT_TOLERANCE && backward <= PLACEMENT_TOLERANCE && best.as_ref().is_none_or(|(b, _)| norm < *b) {
                    *best = Some((norm, full));
                } else if !(residual <= PLACEMENT_TOLERANCE && backward <= PLACEMENT_TOLERANCE) {
                    last = Some(Error::NoSolution(format!(
                        "the placed closed loop misses the desired characteristic polynomial (backward error {}, Cayley–Hamilton residual {})",
                        Sig(backward, 3),
                        Sig(residual, 3)
                    )));
                }
            }
            Err(e) => last = Some(e),
        }
    };
    for k0 in &prefeedbacks {
        for g in &directions {
            consider(k0, g, &mut best);
        }
    }
    if best.is_none() {
        let scale = (a.norm() / b.norm().max(f64::MIN_POSITIVE)).max(1e-3);
        for _ in 0..16 {
            let g = DMatrix::from_fn(m, 1, |_, _| 2.0 * rng.uniform() - 1.0);
            let k0 = DMatrix::from_fn(m, n, |_, _| (2.0 * rng.uniform() - 1.0) * scale);
            consider(&k0, &g, &mut best);
        }
    }
    match best {
        Some((_, f)) => Ok(f),
        None => Err(last.unwrap_or_else(|| Error::NoSolution("pole placement failed for every input direction tried".into()))),
    }
}

/// First-order backward error of a desired characteristic polynomial at `M`: the largest
/// `|c_k(M) − c_k| / ((1 + ‖M‖_F) ‖N_k‖_F)` over `k = 1 … n`, where `c_k(M)` and `N_k` come
/// from the Faddeev–LeVerrier recursion `N_1 = I`, `c_k(M) = −tr(M N_k)/k`,
/// `N_{k+1} = M N_k + c_k(M) I`.
///
/// The `N_k` are the coefficients of the adjugate, `adj(zI − M) = Σ_k N_k z^{n−k}`, so by
/// Jacobi's formula a perturbation `E` of `M` changes `c_k(M)` by `−tr(N_k E)` to first order:
/// `‖N_k‖_F ‖E‖_F` bounds the change, and a value `β` says that no perturbation smaller than
/// about `β (1 + ‖M‖_F)` explains the mismatch — the closed loop is `β`-relatively away from
/// one with the desired poles (to first order). Unlike [`characteristic_residual`] it is not
/// normalised by `‖M‖^n`, which makes that residual lenient for strongly non-normal closed
/// loops (large gains).
pub fn characteristic_backward_error(coeffs: &[f64], m: &DMatrix<f64>) -> f64 {
    let n = m.nrows();
    if coeffs.len() != n + 1 {
        return f64::INFINITY;
    }
    let scale = 1.0 + m.norm();
    let mut nk = DMatrix::<f64>::identity(n, n);
    let mut worst: f64 = 0.0;
    for (k, want) in coeffs.iter().enumerate().skip(1) {
        let sensitivity = nk.norm();
        let mn = m * &nk;
        let c = -mn.trace() / k as f64;
        let e = (c - want).abs() / (scale * sensitivity).max(f64::MIN_POSITIVE);
        worst = if e.is_nan() { f64::INFINITY } else { worst.max(e) };
        nk = mn + DMatrix::<f64>::identity(n, n) * c;
    }
    worst
}

/// The result of [`place_robust`].
#[derive(Debug, Clone)]
pub struct RobustPlacement {
    /// The gain `F` (m × n); closed loop `a + b F`.
    pub f: DMatrix<f64>,
    /// `κ₂(X)` of the closed-loop eigenvector matrix in real form (unit-length columns for real
    /// poles; for a pair `α ± iβ` with eigenvector `x = x_r + i x_i`, `‖x‖ = 1`, the two columns
    /// `x_r`, `x_i`). It bounds how far the poles move under a perturbation of the closed loop
    /// (Bauer–Fike).
    pub eigenvector_condition: f64,
    /// Certified bound on the distance of every eigenvalue of `a + b F` from the desired poles
    /// (see [`place_robust`]).
    pub pole_error_bound: f64,
    /// Sweeps of the iteration (at most [`ROBUST_SWEEPS`]).
    pub sweeps: usize,
}

/// Upper limit on the sweeps of [`place_robust`]'s iteration (it stops earlier once a sweep
/// improves `κ₂(X)` by less than 0.1 %).
pub const ROBUST_SWEEPS: usize = 40;

/// A desired pole, or a complex pair `α ± iβ` (β > 0) held as one real 2 × 2 block.
#[derive(Debug, Clone, Copy)]
struct Slot {
    re: f64,
    im: f64,
}

impl Slot {
    fn width(self) -> usize {
        if self.im > 0.0 {
            2
        } else {
            1
        }
    }
}

/// Groups `poles` into real poles and conjugate pairs (partners within 1e-9, as
/// [`validate_poles`] accepts them).
fn pole_slots(poles: &[C64]) -> Result<Vec<Slot>> {
    let mut used = vec![false; poles.len()];
    let mut slots = Vec::new();
    for (i, p) in poles.iter().enumerate() {
        if used[i] {
            continue;
        }
        used[i] = true;
        if !(p.re.is_finite() && p.im.is_finite()) {
            return Err(Error::invalid("poles", format!("contains a non-finite pole ({})", format_complex(*p))));
        }
        if p.im == 0.0 {
            slots.push(Slot { re: p.re, im: 0.0 });
            continue;
        }
        let partner = (0..poles.len()).find(|&j| !used[j] && (poles[j] - p.conj()).norm() <= 1e-9 * (1.0 + p.norm()));
        match partner {
            Some(j) => {
                used[j] = true;
                let q = poles[j];
                slots.push(Slot { re: 0.5 * (p.re + q.re), im: 0.5 * (p.im - q.im).abs() });
            }
            None => {
                return Err(Error::invalid("poles", format!("is not self-conjugate: {} has no partner {}", format_complex(*p), format_complex(p.conj()))));
            }
        }
    }
    Ok(slots)
}

/// An orthonormal basis (q × (q − p) columns) of the null space of the p × q matrix `w`, p ≤ q,
/// from the Householder QR factorisation `[wᵀ I_q] = Q R`: `wᵀ = Q₁ R₁₁` uses only the first p
/// columns of the orthogonal `Q`, so the other q − p are orthogonal to the rows of `w` whatever
/// its rank (`w Q₂ = R₁₁ᵀ Q₁ᵀ Q₂ = 0` to rounding).
fn null_basis(w: &DMatrix<f64>) -> DMatrix<f64> {
    let (p, q) = w.shape();
    if p == 0 {
        return DMatrix::identity(q, q);
    }
    let mut stacked = DMatrix::zeros(q, p + q);
    stacked.view_mut((0, 0), (q, p)).copy_from(&w.transpose());
    stacked.view_mut((0, p), (q, q)).fill_with_identity();
    let qm = stacked.qr().q();
    qm.columns(p, q - p).into_owned()
}

/// The real block diagonal `Λ_r` of the slots: `λ` for a real pole, `[α β; −β α]` for a pair
/// (so that `M [x_r x_i] = [x_r x_i] [α β; −β α]` is `M x = (α + iβ) x`).
fn block_diagonal(slots: &[Slot], n: usize) -> DMatrix<f64> {
    let mut l = DMatrix::zeros(n, n);
    let mut c = 0;
    for s in slots {
        if s.width() == 1 {
            l[(c, c)] = s.re;
        } else {
            l[(c, c)] = s.re;
            l[(c + 1, c + 1)] = s.re;
            l[(c, c + 1)] = s.im;
            l[(c + 1, c)] = -s.im;
        }
        c += s.width();
    }
    l
}

/// `κ₂` of `x` from the checked SVD (infinite when singular).
fn condition(x: &DMatrix<f64>) -> Result<f64> {
    crate::linalg::condition_number(x)
}

/// Certified bound on the distance of the eigenvalues of `m` from those of the normal
/// block-diagonal `l`, given a nonsingular `x` with `m x ≈ x l`.
///
/// With `R = m x − x l`, `m = x (l + x⁻¹R) x⁻¹`, so by the Bauer–Fike theorem for the normal
/// `l` every eigenvalue of `m` lies within `δ = ‖x⁻¹R‖₂ ≤ ‖R‖_F / σ_min(x)` of an eigenvalue of
/// `l`; by continuity along `l + t x⁻¹R`, `t ∈ [0, 1]`, each connected union of these discs holds
/// as many eigenvalues of `m` as of `l` (multiplicities included). `‖R‖_F` is increased by a
/// bound on its own rounding (`n ε (‖m‖_F ‖x‖_F + ‖x l‖_F)`) and `σ_min` decreased by the
/// accuracy the SVD is checked to (`1e-11 ‖x‖_F`). Infinite when `x` is singular to that accuracy.
fn bauer_fike_bound(m: &DMatrix<f64>, x: &DMatrix<f64>, l: &DMatrix<f64>) -> Result<f64> {
    let n = x.nrows();
    let xl = x * l;
    let residual = (m * x - &xl).norm() + n as f64 * f64::EPSILON * (m.norm() * x.norm() + xl.norm());
    let smin = svd(x)?.s.last().copied().unwrap_or(0.0) - 1e-11 * x.norm();
    Ok(if smin > 0.0 && residual.is_finite() { residual / smin } else { f64::INFINITY })
}

/// State feedback `F` placing the eigenvalues of `a + b F` at `poles` with a well-conditioned
/// closed-loop eigenvector matrix: method 0 of Kautsky, Nichols & Van Dooren (1985), written
/// from the paper's description.
///
/// ```text
/// B = [U0 U1] [Σ Vᵀ; 0]                        (SVD; rank r = columns of U0)
/// S_j = N(U1ᵀ (A − λ_j I))                      allowable eigenvectors of λ_j (dimension r)
/// X = [x_1 … x_n], x_j ∈ S_j, ‖x_j‖ = 1         chosen to make X well conditioned
/// A + B F = X Λ X⁻¹,  F = B⁺ (X Λ X⁻¹ − A)      (B⁺ = V Σ⁻¹ U0ᵀ)
/// ```
/// `U1ᵀ(A + BF − λ_j I) x_j = 0` for `x_j ∈ S_j` because `U1ᵀB = 0`; so any nonsingular such `X`
/// gives `(A + BF) X = X Λ`. Method 0 sweeps over the poles, replacing each `x_j` by the unit
/// vector of `S_j` closest to the normal `y_j` of the space spanned by the other columns
/// (`x_j = S_j S_jᵀ y_j / ‖S_jᵀ y_j‖`, the choice of largest angle to that space). A complex pair
/// `λ, λ̄` takes the conjugate vectors `x, x̄` and is handled in real form by its two columns
/// `[x_r x_i]`: the normals of the other n − 2 columns span a plane `Y`, and `x` is taken
/// closest to one of `Y (1, ±i)/√2`, the directions whose real and imaginary parts are
/// orthogonal and of equal length (the projection onto the complex `S_j` is that onto its real
/// embedding `{(x_r, x_i)}`, a real subspace of dimension 2r). A pole repeated k ≤ r times gets
/// k independent vectors of the same `S_j`. The sweeps stop when `κ₂(X)` improves by less than
/// 0.1 % (at most [`ROBUST_SWEEPS`]); the best `X` seen is kept.
///
/// The result is **checked**, not trusted: [`RobustPlacement::pole_error_bound`] is a
/// Bauer–Fike bound (see the reference) computed from the residual of `(A + BF) X = X Λ` and
/// `σ_min(X)`, and must be at most [`PLACEMENT_TOLERANCE`] · max(1, ‖A + BF‖_F). Unlike the
/// Cayley–Hamilton residual, this certificate also holds for the non-cyclic closed loops a
/// repeated pole gives here (a diagonalisable `A + BF` with a double eigenvalue satisfies
/// `φ(A + BF) = 0` for polynomials `φ` other than its characteristic one).
///
/// # Errors
/// [`Error::Invalid`] for a pole set that is not self-conjugate; [`Error::NotSupported`] when a
/// pole is repeated more than r times (no diagonalisable closed loop has it; [`place_multi`]
/// then uses Heymann's reduction); [`Error::NoSolution`] when `b` is zero or the certificate
/// fails (an ill-conditioned or uncontrollable pair).
///
/// ## Reference
/// J. Kautsky, N. K. Nichols, P. Van Dooren, "Robust pole assignment in linear state
/// feedback", Int. J. Control 41 (1985) 1129–1155, method 0 \[KNV85\]; the certificate
/// after F. L. Bauer, C. T. Fike, "Norms and exclusion theorems", Numer. Math. 2 (1960)
/// 137–141 \[BF60\].
// `!(a <= b)` on purpose: a NaN must fail the checks.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
pub fn place_robust(a: &DMatrix<f64>, b: &DMatrix<f64>, poles: &[C64]) -> Result<RobustPlacement> {
    let (n, m) = (a.nrows(), b.ncols());
    if n == 0 || a.ncols() != n || b.nrows() != n || poles.len() != n {
        return Err(Error::Internal("place_robust: mis-sized a, b or poles".into()));
    }
    if !(crate::linalg::all_finite(a) && crate::linalg::all_finite(b)) {
        return Err(Error::Numerical("pole placement of a model with non-finite entries".into()));
    }
    let slots = pole_slots(poles)?;
    // B = U Σ Vᵀ, padded with zero columns to at least n so that U is n × n.
    let mut padded = DMatrix::zeros(n, m.max(n));
    padded.view_mut((0, 0), (n, m)).copy_from(b);
    let d = svd(&padded)?;
    let top = d.s.first().copied().unwrap_or(0.0);
    let r = d.s.iter().filter(|&&s| s > 1e-12 * top).count();
    if !(top > 0.0) || r == 0 {
        return Err(Error::NoSolution("the input matrix is zero: no input moves the state".into()));
    }
    for (i, s) in slots.iter().enumerate() {
        let k = slots.iter().filter(|t| (t.re - s.re).abs() <= 1e-9 * (1.0 + s.re.abs()) && (t.im - s.im).abs() <= 1e-9 * (1.0 + s.im.abs())).count();
        if k > r && slots[..i].iter().all(|t| (t.re - s.re).abs() > 1e-9 * (1.0 + s.re.abs()) || (t.im - s.im).abs() > 1e-9 * (1.0 + s.im.abs())) {
            return Err(Error::NotSupported(format!(
                "pole {} is repeated {k} times, more than the {r} independent input directions: no diagonalisable closed loop has it",
                format_complex(C64::new(s.re, s.im))
            )));
        }
    }
    let u1t = d.u.columns(r, n - r).transpose();
    // B⁺ = V_r Σ_r⁻¹ U0ᵀ (the first m rows of V: the padding columns carry no singular vector
    // of a nonzero singular value).
    let pinv = DMatrix::from_fn(m, n, |i, j| (0..r).map(|k| d.v[(i, k)] * d.u[(j, k)] / d.s[k]).sum::<f64>());
    // Allowable subspaces: n × r (real pole) or 2n × 2r (real embedding of a complex pair).
    let bases: Vec<DMatrix<f64>> = slots
        .iter()
        .map(|s| {
            let shifted = &u1t * (a - DMatrix::<f64>::identity(n, n) * s.re);
            if s.width() == 1 {
                null_basis(&shifted)
            } else {
                // U1ᵀ(A − (α + iβ) I) (x_r + i x_i) = 0 in real form.
                let p = n - r;
                let imag = &u1t * (-s.im);
                let mut w = DMatrix::zeros(2 * p, 2 * n);
                w.view_mut((0, 0), (p, n)).copy_from(&shifted);
                w.view_mut((0, n), (p, n)).copy_from(&(-&imag));
                w.view_mut((p, 0), (p, n)).copy_from(&imag);
                w.view_mut((p, n), (p, n)).copy_from(&shifted);
                null_basis(&w)
            }
        })
        .collect();
    // Start: the k-th repetition of a pole takes the k-th basis vector of its subspace.
    let mut x = DMatrix::zeros(n, n);
    let mut starts = Vec::with_capacity(slots.len());
    let mut c = 0;
    for (i, s) in slots.iter().enumerate() {
        let rep = slots[..i].iter().filter(|t| (t.re - s.re).abs() <= 1e-9 * (1.0 + s.re.abs()) && (t.im - s.im).abs() <= 1e-9 * (1.0 + s.im.abs())).count();
        let basis = &bases[i];
        let v = basis.column((s.width() * rep) % basis.ncols().max(1));
        if s.width() == 1 {
            x.set_column(c, &v);
        } else {
            x.set_column(c, &v.rows(0, n));
            x.set_column(c + 1, &v.rows(n, n));
        }
        starts.push(c);
        c += s.width();
    }
    let mut best = (condition(&x)?, x.clone());
    let mut sweeps = 0;
    for sweep in 1..=ROBUST_SWEEPS {
        sweeps = sweep;
        for (i, s) in slots.iter().enumerate() {
            let (c, w) = (starts[i], s.width());
            let mut others = DMatrix::zeros(n, n - w);
            let mut k = 0;
            for j in 0..n {
                if j < c || j >= c + w {
                    others.set_column(k, &x.column(j));
                    k += 1;
                }
            }
            let normals = null_basis(&others.transpose()); // n × w
            let basis = &bases[i];
            if w == 1 {
                let p = basis * (basis.transpose() * normals.column(0));
                let norm = p.norm();
                if norm > 1e-8 {
                    x.set_column(c, &(p / norm));
                }
            } else {
                let mut chosen: Option<nalgebra::DVector<f64>> = None;
                for sign in [1.0, -1.0] {
                    let mut y = nalgebra::DVector::zeros(2 * n);
                    y.rows_mut(0, n).copy_from(&normals.column(0));
                    y.rows_mut(n, n).copy_from(&(normals.column(1) * sign));
                    let p = basis * (basis.transpose() * y);
                    if chosen.as_ref().is_none_or(|q| p.norm() > q.norm()) {
                        chosen = Some(p);
                    }
                }
                if let Some(p) = chosen {
                    let norm = p.norm();
                    if norm > 1e-8 {
                        x.set_column(c, &(p.rows(0, n) / norm));
                        x.set_column(c + 1, &(p.rows(n, n) / norm));
                    }
                }
            }
        }
        let kappa = condition(&x)?;
        let improved = kappa < best.0 * (1.0 - 1e-3);
        if kappa < best.0 {
            best = (kappa, x.clone());
        }
        if !improved {
            break;
        }
    }
    let (kappa, x) = best;
    if !kappa.is_finite() {
        return Err(Error::NoSolution("the robust pole placement found no independent closed-loop eigenvectors".into()));
    }
    let l = block_diagonal(&slots, n);
    // X Λ X⁻¹ from Xᵀ Mᵀ = (X Λ)ᵀ.
    let closed = crate::linalg::solve(&x.transpose(), &(&x * &l).transpose(), "the closed-loop eigenvector matrix")?.transpose();
    let f = pinv * (closed - a);
    let cl = a + b * &f;
    let bound = bauer_fike_bound(&cl, &x, &l)?;
    if !(bound <= PLACEMENT_TOLERANCE * cl.norm().max(1.0)) {
        return Err(Error::NoSolution(format!(
            "the robust pole placement misses its check: the achieved poles are certified only within {} of the desired ones \
             (eigenvector condition number {})",
            Sig(bound, 3),
            Sig(kappa, 3)
        )));
    }
    Ok(RobustPlacement { f, eigenvector_condition: kappa, pole_error_bound: bound, sweeps })
}

/// Largest eigenvalue modulus of `a`.
///
/// # Errors
/// When the eigenvalue computation fails its checks.
pub fn spectral_radius(a: &DMatrix<f64>) -> Result<f64> {
    Ok(eigenvalues(a)?.iter().map(|z| z.norm()).fold(0.0, f64::max))
}

/// Discrete-time LQR: the gain `F` (closed loop `a + b F`, so `F = −K`) minimising
/// `Σ xᵀQx + uᵀRu`, from the stabilising solution of the discrete algebraic Riccati equation
/// `P = Q + AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA`, found by fixed-point iteration from `P = Q`
/// (at most 100 000 iterations, stopping at 1e-14 relative change).
///
/// The gain is returned only if it stabilises the model (spectral radius of `a + b F` below 1).
///
/// # Errors
/// [`Error::Invalid`] for mis-sized or non-symmetric weights; [`Error::NoSolution`] when the
/// iteration does not converge (the pair is not stabilisable) or converges to a gain that does
/// not stabilise (Q does not weight an unstable mode, e.g. Q = 0).
pub fn dlqr(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    let m = b.ncols();
    if q.shape() != (n, n) {
        return Err(Error::invalid("q", format!("must be {n}×{n} (got {}×{})", q.nrows(), q.ncols())));
    }
    if r.shape() != (m, m) {
        return Err(Error::invalid("r", format!("must be {m}×{m} (got {}×{})", r.nrows(), r.ncols())));
    }
    if (q - q.transpose()).norm() > 1e-12 * (1.0 + q.norm()) {
        return Err(Error::invalid("q", "must be symmetric"));
    }
    if r.clone().cholesky().is_none() {
        return Err(Error::invalid("r", "must be symmetric positive definite"));
    }
    let mut p = q.clone();
    for _ in 0..100_000 {
        let btp = b.transpose() * &p;
        let gain = crate::linalg::solve(&(r + &btp * b), &(&btp * a), "R + BᵀPB")?;
        let next = q + a.transpose() * &p * a - a.transpose() * &p * b * &gain;
        let change = (&next - &p).norm();
        p = next;
        if !crate::linalg::all_finite(&p) {
            break;
        }
        if change <= 1e-14 * (1.0 + p.norm()) {
            let btp = b.transpose() * &p;
            let f = -crate::linalg::solve(&(r + &btp * b), &(&btp * a), "R + BᵀPB")?;
            // A converged iteration is not enough: with Q = 0, P = 0 is a fixed point and F = 0
            // "converges" at once, leaving an unstable plant unstable.
            let rho = spectral_radius(&(a + b * &f))?;
            if rho.is_nan() || rho >= 1.0 {
                return Err(Error::NoSolution(format!(
                    "the LQR gain does not stabilise the model (closed-loop spectral radius {}): Q must weight every unstable mode",
                    Sig(rho, 4)
                )));
            }
            return Ok(f);
        }
    }
    Err(Error::NoSolution("the Riccati iteration did not converge: check that (A, B) is stabilisable and Q weights every unstable mode".into()))
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn pseudo_random(rows: usize, cols: usize, seed: u64) -> DMatrix<f64> {
        let mut rng = crate::rng::Rng::new(seed);
        DMatrix::from_fn(rows, cols, |_, _| 2.0 * rng.uniform() - 1.0)
    }

    #[test]
    fn deadbeat_placement_is_accepted_and_makes_the_closed_loop_nilpotent() {
        // A k-fold pole: the computed eigenvalues of A + bF scatter by ~ε^(1/4) ≈ 1e-4 around 0,
        // yet F is right: (A + bF)^4 = 0 to rounding (Cayley–Hamilton with φ(z) = z^4).
        let a = pseudo_random(4, 4, 31) * 1.5;
        let b = pseudo_random(4, 1, 32);
        let f = place(&a, &b, &[C64::new(0.0, 0.0); 4]).unwrap();
        let cl = &a + &b * &f;
        let p4 = &cl * &cl * &cl * &cl;
        assert!(p4.norm() < 1e-10 * cl.norm().powi(4).max(1.0), "‖(A+bF)^4‖ = {}", p4.norm());
        // The same check refuses a gain that is merely close.
        let mut wrong = f.clone();
        wrong[(0, 0)] += 1e-6 * f.norm();
        assert!(characteristic_residual(&poly_from_roots(&[C64::new(0.0, 0.0); 4]), &(&a + &b * &wrong)) > PLACEMENT_TOLERANCE);
    }

    #[test]
    fn place_multi_places_several_inputs_and_non_cyclic_plants() {
        let poles = vec![C64::new(0.2, 0.3), C64::new(0.2, -0.3), C64::new(-0.4, 0.0), C64::new(0.5, 0.0), C64::new(0.1, 0.0)];
        let a = pseudo_random(5, 5, 41);
        let b = pseudo_random(5, 2, 42);
        let f = place_multi(&a, &b, &poles).unwrap();
        assert_eq!(f.shape(), (2, 5));
        let mut got = eigenvalues(&(&a + &b * &f)).unwrap();
        let mut want = poles.clone();
        matlab_sort(&mut got);
        matlab_sort(&mut want);
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).norm() < 1e-7, "{got:?} vs {want:?}");
        }
        // A = I (not cyclic: no single input direction controls it) with B = I₃ (controllable).
        let eye = DMatrix::<f64>::identity(3, 3);
        let p3 = vec![C64::new(0.1, 0.0), C64::new(0.2, 0.0), C64::new(0.3, 0.0)];
        let f = place_multi(&eye, &eye, &p3).unwrap();
        let residual = characteristic_residual(&poly_from_roots(&p3), &(&eye + &f));
        assert!(residual < PLACEMENT_TOLERANCE, "{residual}");
    }

    #[test]
    fn robust_placement_with_as_many_inputs_as_states_gives_orthonormal_eigenvectors() {
        // With B = I every vector is allowable (S_j = R^n), so the best eigenvector matrix for
        // distinct real poles is orthogonal: κ₂(X) = 1, and A + BF = XΛXᵀ is symmetric.
        let a = pseudo_random(4, 4, 51);
        let b = DMatrix::<f64>::identity(4, 4);
        let poles: Vec<C64> = [0.1, -0.3, 0.5, 0.7].iter().map(|&p| C64::new(p, 0.0)).collect();
        let p = place_robust(&a, &b, &poles).unwrap();
        assert!(p.eigenvector_condition < 1.0 + 1e-9, "κ = {}", p.eigenvector_condition);
        let cl = &a + &p.f;
        assert!((&cl - cl.transpose()).norm() < 1e-12 * cl.norm(), "{cl}");
        // The trace and the determinant of the closed loop are those of the poles.
        assert!((cl.trace() - 1.0).abs() < 1e-12);
        assert!((cl.determinant() - 0.1 * -0.3 * 0.5 * 0.7).abs() < 1e-13);
    }

    #[test]
    fn the_bauer_fike_certificate_bounds_the_pole_error_of_a_perturbed_closed_loop() {
        // M = X diag(0.2, 0.6) X⁻¹ exactly; M + E moves the poles, and the bound covers the move.
        let x = DMatrix::from_row_slice(2, 2, &[1.0, 0.6, 0.0, 0.8]);
        let l = DMatrix::from_row_slice(2, 2, &[0.2, 0.0, 0.0, 0.6]);
        let m = &x * &l * x.clone().try_inverse().unwrap();
        assert!(bauer_fike_bound(&m, &x, &l).unwrap() < 1e-14);
        let e = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 1e-2, 0.0]);
        let bound = bauer_fike_bound(&(&m + &e), &x, &l).unwrap();
        let moved = eigenvalues(&(&m + &e)).unwrap();
        let error = moved.iter().map(|z| (z - C64::new(0.2, 0.0)).norm().min((z - C64::new(0.6, 0.0)).norm())).fold(0.0, f64::max);
        assert!(error > 1e-3 && error <= bound && bound < 0.1, "error {error}, bound {bound}");
    }

    #[test]
    fn a_pole_repeated_beyond_the_inputs_falls_back_to_heymann_and_is_still_placed() {
        // Deadbeat on 4 states with 2 inputs: no diagonalisable closed loop has a 4-fold pole.
        let a = pseudo_random(4, 4, 61);
        let b = pseudo_random(4, 2, 62);
        let zeros = [C64::new(0.0, 0.0); 4];
        assert!(matches!(place_robust(&a, &b, &zeros), Err(Error::NotSupported(_))));
        let f = place_multi(&a, &b, &zeros).unwrap();
        let cl = &a + &b * &f;
        let p4 = &cl * &cl * &cl * &cl;
        assert!(p4.norm() < 1e-9 * cl.norm().powi(4).max(1.0), "‖(A+BF)^4‖ = {}", p4.norm());
        // Twice repeated with two inputs is the robust method's own case.
        let twice = [C64::new(0.3, 0.0), C64::new(0.3, 0.0), C64::new(0.5, 0.0), C64::new(-0.2, 0.0)];
        assert!(place_robust(&a, &b, &twice).is_ok());
    }

    #[test]
    fn the_characteristic_backward_error_is_the_coefficient_error_over_its_sensitivity() {
        // M = diag(0.2, 0.6): c(M) = (1, −0.8, 0.12), N_1 = I, N_2 = M − 0.8 I = diag(−0.6, −0.2).
        // Desired (0.2, 0.6 + δ): c = (1, −0.8 − δ, 0.12 + 0.2δ); the errors over
        // (1 + ‖M‖_F)‖N_k‖_F are δ/(1.632·√2) and 0.2δ/(1.632·√0.4): the first is larger.
        let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![0.2, 0.6]));
        let delta = 1e-6;
        let want = delta / ((1.0 + 0.4_f64.sqrt()) * 2.0_f64.sqrt());
        let got = characteristic_backward_error(&poly_from_roots(&[C64::new(0.2, 0.0), C64::new(0.6 + delta, 0.0)]), &m);
        assert!((got - want).abs() < 1e-9 * want, "{got} vs {want}");
        assert!(characteristic_backward_error(&poly_from_roots(&[C64::new(0.2, 0.0), C64::new(0.6, 0.0)]), &m) < 1e-16);
    }

    #[test]
    fn poles_that_are_not_self_conjugate_are_refused_in_words() {
        let a = pseudo_random(3, 3, 71);
        let b = pseudo_random(3, 2, 72);
        let e = place_multi(&a, &b, &[C64::new(0.1, 0.2), C64::new(0.1, 0.3), C64::new(0.5, 0.0)]).unwrap_err().to_string();
        assert!(e.starts_with("poles") && e.contains("self-conjugate") && e.contains("0.1+0.2i"), "{e}");
    }

    #[test]
    fn lqr_with_zero_state_weight_on_an_unstable_plant_is_refused() {
        // Q = 0 makes P = 0 a fixed point of the iteration: F = 0 "converges" at once.
        let a = DMatrix::from_row_slice(2, 2, &[1.2, 0.1, 0.0, 0.5]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let e = dlqr(&a, &b, &DMatrix::zeros(2, 2), &DMatrix::from_element(1, 1, 1.0)).unwrap_err();
        assert!(matches!(e, Error::NoSolution(_)) && e.to_string().contains("spectral radius 1.2"), "{e}");
        // With a weight on the unstable state it works, and stabilises.
        let q = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 0.0]));
        let f = dlqr(&a, &b, &q, &DMatrix::from_element(1, 1, 1.0)).unwrap();
        assert!(spectral_radius(&(&a + &b * f)).unwrap() < 1.0);
    }

    #[test]
    fn canonical_pair_has_the_requested_eigenvalues() {
        let poles = vec![C64::new(0.3, 0.2), C64::new(0.3, -0.2), C64::new(6e-5, 0.0), C64::new(0.9, 0.0)];
        let (ad, bd) = canonical_pair(&poles);
        let mut got = eigenvalues(&ad).unwrap();
        let mut want = poles.clone();
        matlab_sort(&mut got);
        matlab_sort(&mut want);
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).norm() < 1e-10);
        }
        assert!(is_controllable(&ad, &bd).unwrap());
    }

    #[test]
    fn place_puts_poles_where_asked_and_refuses_uncontrollable_pairs() {
        let a = DMatrix::from_row_slice(3, 3, &[1.1, 0.2, 0.0, 0.0, 0.9, 0.3, 0.1, 0.0, 1.3]);
        let b = DMatrix::from_row_slice(3, 1, &[0.0, 0.0, 1.0]);
        let poles = vec![C64::new(0.5, 0.1), C64::new(0.5, -0.1), C64::new(0.2, 0.0)];
        let f = place(&a, &b, &poles).unwrap();
        let mut got = eigenvalues(&(&a + &b * f)).unwrap();
        matlab_sort(&mut got);
        let mut want = poles.clone();
        matlab_sort(&mut want);
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).norm() < 1e-10);
        }
        let diag = DMatrix::from_row_slice(2, 2, &[0.5, 0.0, 0.0, 0.7]);
        let b1 = DMatrix::from_row_slice(2, 1, &[1.0, 0.0]);
        assert!(matches!(place(&diag, &b1, &[C64::new(0.1, 0.0), C64::new(0.2, 0.0)]), Err(Error::NoSolution(_))));
        let b2 = DMatrix::<f64>::identity(2, 2);
        assert!(matches!(place(&diag, &b2, &[C64::new(0.1, 0.0), C64::new(0.2, 0.0)]), Err(Error::NotSupported(_))));
    }

    #[test]
    fn dlqr_of_a_scalar_system_solves_the_scalar_riccati_equation() {
        // x+ = a x + b u: p = q + a²p − a²b²p²/(r + b²p); closed-form positive root.
        let (a, b, q, r) = (1.2_f64, 0.5_f64, 2.0_f64, 1.0_f64);
        // b² p² + (r − a² r − q b²) p − q r = 0
        let (qa, qb, qc) = (b * b, r - a * a * r - q * b * b, -q * r);
        let p = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        let want = -(b * p * a) / (r + b * b * p);
        let f = dlqr(&DMatrix::from_element(1, 1, a), &DMatrix::from_element(1, 1, b), &DMatrix::from_element(1, 1, q), &DMatrix::from_element(1, 1, r)).unwrap();
        assert!((f[(0, 0)] - want).abs() < 1e-12);
    }

    #[test]
    fn parse_poles_reads_real_and_complex_forms() {
        let p = parse_poles("0.5253, 0.5745; 0.763\n6.04e-5", "poles").unwrap();
        assert_eq!(p.len(), 4);
        assert!((p[3].re - 6.04e-5).abs() < 1e-20);
        let c = parse_poles("0.3+0.2i, 0.3 - 0.2i, -1e-3+2e-4j, 0.5i, -i", "poles").unwrap();
        assert_eq!(c[0], C64::new(0.3, 0.2));
        assert_eq!(c[1], C64::new(0.3, -0.2));
        assert_eq!(c[2], C64::new(-1e-3, 2e-4));
        assert_eq!(c[3], C64::new(0.0, 0.5));
        assert_eq!(c[4], C64::new(0.0, -1.0));
    }

    #[test]
    fn pole_errors_name_the_field_and_the_value() {
        let e = parse_poles("0.5, abc", "desiredPoles.sub1").unwrap_err().to_string();
        assert!(e.contains("desiredPoles.sub1") && e.contains("abc"), "{e}");
        let e = parse_poles(" , ", "desiredPoles.sub2").unwrap_err().to_string();
        assert!(e.contains("desiredPoles.sub2") && e.contains("empty"), "{e}");
        let e = validate_poles(&[C64::new(0.5, 0.0)], 2, "desiredPoles.sub2").unwrap_err().to_string();
        assert!(e.contains("desiredPoles.sub2") && e.contains("exactly 2") && e.contains("got 1"), "{e}");
        let e = validate_poles(&[C64::new(1.0, 0.0), C64::new(0.5, 0.0)], 2, "desiredPoles.sub2").unwrap_err().to_string();
        assert!(e.contains("desiredPoles.sub2") && e.contains("unit circle") && e.contains('1'), "{e}");
        let e = validate_poles(&[C64::new(0.3, 0.2), C64::new(0.3, 0.2)], 2, "desiredPoles.sub2").unwrap_err().to_string();
        assert!(e.contains("self-conjugate") && e.contains("0.3+0.2i"), "{e}");
        assert!(validate_poles(&[C64::new(0.3, 0.2), C64::new(0.3, -0.2)], 2, "p").is_ok());
    }
}
