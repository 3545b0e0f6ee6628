//! The crate's random numbers: a named, pinned generator behind `rand`'s traits, so that a seed
//! printed on the page gives the same data natively, in node and in the browser.
//!
//! - The generator is xoshiro256++ ([`rand_xoshiro::Xoshiro256PlusPlus`], version pinned by
//!   Cargo.lock), seeded through SplitMix64 (`SeedableRng::seed_from_u64`).
//! - Uniform doubles are `rand`'s `StandardUniform` for `f64`: the top 53 bits times 2⁻⁵³, on
//!   `[0, 1)`.
//! - Normal deviates use the Box–Muller transform written here (not `rand_distr`'s ziggurat,
//!   whose tables and rejection steps could change between versions); the second deviate of each
//!   pair is kept for the next call.
//!
//! `tests` below pins the first values of the streams the experiment uses: if a dependency update
//! ever changed them, every seed a teacher has shared would silently show other data.
//!
//! Fresh seeds (the page's "new" buttons, `ddpp … --seed random`) come from the operating system
//! through [`getrandom`] (in the browser, `crypto.getRandomValues`) and are shown to the user, so
//! the run can be reproduced.
//!
//! ## Reference
//! Blackman & Vigna, "Scrambled linear pseudorandom number generators" \[BV21\]; G. E. P. Box,
//! M. E. Muller, "A note on the generation of random normal deviates", Ann. Math. Stat. 29
//! (1958) \[BM58\].

use rand::{Rng as _, RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::error::{Error, Result};

/// A seeded generator: xoshiro256++ with a Box–Muller normal on top.
#[derive(Debug, Clone)]
pub struct Rng {
    inner: Xoshiro256PlusPlus,
    spare_normal: Option<f64>,
}

impl Rng {
    /// A generator whose whole stream is determined by `seed`.
    pub fn new(seed: u64) -> Self {
        Rng { inner: Xoshiro256PlusPlus::seed_from_u64(seed), spare_normal: None }
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.inner.next_u64()
    }

    /// Uniform on `[0, 1)` with 53 random bits (`rand`'s `StandardUniform`).
    pub fn uniform(&mut self) -> f64 {
        self.inner.random::<f64>()
    }

    /// Standard normal deviate (Box–Muller; the second deviate of each pair is kept).
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare_normal.take() {
            return z;
        }
        // 1 - uniform() lies in (0, 1], so the logarithm is finite.
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        let radius = (-2.0 * u1.ln()).sqrt();
        let angle = 2.0 * std::f64::consts::PI * u2;
        self.spare_normal = Some(radius * angle.sin());
        radius * angle.cos()
    }
}

/// A fresh seed from the operating system's random source (the browser's
/// `crypto.getRandomValues` in the page), for the "new" buttons and `--seed random`.
///
/// # Errors
/// [`Error::NotSupported`] when the platform offers no random source.
pub fn fresh_seed() -> Result<u32> {
    getrandom::u32().map_err(|e| Error::NotSupported(format!("no random source for a fresh seed: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn xoshiro_matches_the_authors_reference_stream() {
        // Reference: xoshiro256++ with state {1, 2, 3, 4} (from the authors' C code) gives
        // 41943041, 58720359, 3588806011781223, 3591011842654386, ...
        let mut seed = [0u8; 32];
        for (i, s) in [1u64, 2, 3, 4].iter().enumerate() {
            seed[8 * i..8 * i + 8].copy_from_slice(&s.to_le_bytes());
        }
        let mut r = Xoshiro256PlusPlus::from_seed(seed);
        let got: Vec<u64> = (0..4).map(|_| r.next_u64()).collect();
        assert_eq!(got, vec![41943041, 58720359, 3588806011781223, 3591011842654386]);
    }

    /// The contract with every shared link: these are the first draws of the streams the
    /// experiment uses for seed 1 (excitation stream `(1 << 32) | 1`, noise stream
    /// `(2 << 32) | 1`), as the crate's own xoshiro256++ + SplitMix64 gave them before it moved
    /// to `rand`/`rand_xoshiro`.
    #[test]
    fn the_first_values_of_a_seed_never_change() {
        let mut r = Rng::new((1u64 << 32) | 1);
        let bits: Vec<u64> = (0..3).map(|_| r.next_u64()).collect();
        assert_eq!(bits, vec![12171701501959486355, 11595567084186370859, 9007757698832682653]);
        let mut r = Rng::new((1u64 << 32) | 1);
        let want = [0.6598292605634776, 0.6285969511938134, 0.48831152331487104];
        for w in want {
            assert!((r.uniform() - w).abs() < 1e-16, "uniform stream changed");
        }
        let mut r = Rng::new((2u64 << 32) | 1);
        let want = [-0.5685019366025531, 0.03203832807248629, -1.4877914205110045, -0.46003770157787377];
        for w in want {
            let z = r.normal();
            assert!((z - w).abs() < 1e-14, "normal stream changed: {z} vs {w}");
        }
        let mut r = Rng::new(0);
        assert_eq!(r.next_u64(), 5987356902031041503);
    }

    #[test]
    fn uniform_and_normal_have_the_right_moments() {
        let mut r = Rng::new(7);
        let n = 200_000;
        let u: Vec<f64> = (0..n).map(|_| r.uniform()).collect();
        let mean = u.iter().sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 0.005);
        assert!(u.iter().all(|&x| (0.0..1.0).contains(&x)));
        let z: Vec<f64> = (0..n).map(|_| r.normal()).collect();
        let m = z.iter().sum::<f64>() / n as f64;
        let v = z.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n as f64;
        assert!(m.abs() < 0.01 && (v - 1.0).abs() < 0.02, "mean {m} var {v}");
    }

    #[test]
    fn same_seed_same_stream_different_seed_different_stream() {
        let a: Vec<u64> = {
            let mut r = Rng::new(42);
            (0..8).map(|_| r.next_u64()).collect()
        };
        let b: Vec<u64> = {
            let mut r = Rng::new(42);
            (0..8).map(|_| r.next_u64()).collect()
        };
        let c: Vec<u64> = {
            let mut r = Rng::new(43);
            (0..8).map(|_| r.next_u64()).collect()
        };
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn fresh_seeds_come_from_the_platform_and_differ() {
        let seeds: Vec<u32> = (0..4).map(|_| fresh_seed().unwrap()).collect();
        assert!(seeds.windows(2).any(|w| w[0] != w[1]), "{seeds:?}");
    }
}
