//! Controller design on a model: discrete LQR, pole placement, the controllable canonical pair,
//! and validation and parsing of pole sets.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Num, Result, Sig};
use crate::linalg::{eigenvalues, poly_from_roots, svd, C64};
#[cfg(test)]
use crate::linalg::matlab_sort;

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
/// (the default target of eq. (7); the README's "readings" explain why it reproduces Table 2 best).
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
/// of inputs.
///
/// One input is [`place`]. With several, Heymann's construction reduces the problem to one
/// input: pick `g` (m × 1) with `(a, b g)` controllable and place with `f` on it, `F = g f`. The
/// candidates for `g` are the unit vectors, then fixed pseudo-random combinations (seeded, so
/// the result is reproducible); when `a` itself is not cyclic (a repeated eigenvalue with
/// several Jordan blocks), no `g` works, and a fixed pseudo-random pre-feedback `K0` makes
/// `a + b K0` cyclic first (`F = K0 + g f`). The result passes the check of [`place`].
///
/// # Errors
/// [`Error::NoSolution`] when `(a, b)` is not controllable or no candidate meets the check.
///
/// ## Reference
/// M. Heymann, "Comments on pole assignment in multi-input controllable linear systems",
/// IEEE Trans. Automatic Control 13 (1968) 748–749 \[Hey68\].
pub fn place_multi(a: &DMatrix<f64>, b: &DMatrix<f64>, poles: &[C64]) -> Result<DMatrix<f64>> {
    let (n, m) = (a.nrows(), b.ncols());
    if m == 1 {
        return place(a, b, poles);
    }
    if poles.len() != n {
        return Err(Error::Internal("place_multi: pole count differs from the state dimension".into()));
    }
    if !is_controllable(a, b)? {
        return Err(Error::NoSolution("the model is not controllable: its poles cannot be placed".into()));
    }
    let mut rng = crate::rng::Rng::new(0x5EED_0F4E);
    let scale = (a.norm() / b.norm().max(f64::MIN_POSITIVE)).max(1e-3);
    let mut last = None;
    for attempt in 0..(m + 24) {
        // Unit vectors first, then pseudo-random directions; after m + 8 attempts, also a
        // pseudo-random pre-feedback (needed when `a` is not cyclic).
        let g = if attempt < m {
            DMatrix::from_fn(m, 1, |i, _| if i == attempt { 1.0 } else { 0.0 })
        } else {
            DMatrix::from_fn(m, 1, |_, _| 2.0 * rng.uniform() - 1.0)
        };
        let k0 = if attempt >= m + 8 { DMatrix::from_fn(m, n, |_, _| (2.0 * rng.uniform() - 1.0) * scale) } else { DMatrix::zeros(m, n) };
        let a0 = a + b * &k0;
        match place(&a0, &(b * &g), poles) {
            Ok(f) => {
                let full = k0 + &g * f;
                let residual = characteristic_residual(&poly_from_roots(poles), &(a + b * &full));
                if residual <= PLACEMENT_TOLERANCE {
                    return Ok(full);
                }
            }
            Err(e) => last = Some(e),
        }
    }
    Err(last.unwrap_or_else(|| Error::NoSolution("pole placement failed for every input direction tried".into())))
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
