//! # ddpp — data-driven pole placement
//!
//! A reproduction of Shwe & Yamamoto (2017) \[SY17\]: a nonlinear self-balancing two-wheeled
//! robot is simulated under state feedback while an exciting signal drives it; from the noisy
//! closed-loop record alone, the pole-placement gain F and a model (Â, B̂) are computed by least
//! squares or total least squares, optionally after an FIR prefilter, and judged by the metrics
//! of the paper's Table 2.
//!
//! Layers, dependencies pointing one way (from the faces down; `docs/architecture.md` has the
//! picture and the details):
//! - leaves, importing nothing of the crate: [`error`], [`version`], [`prefilter`] (the order-M
//!   moving average of eqs. (31)–(35)), [`stats`] (order statistics);
//! - numerics: [`linalg`], [`rng`], [`records`] (a record as the estimators see it), [`dataset`]
//!   (CSV import), [`robot`], [`integrator`], [`rig`] (a rig's encoder measurement and its closed
//!   loop), [`design`], [`metrics`], [`informativity`], [`solver`];
//! - experiment and studies: [`config`], [`estimators`] (every estimator on one record),
//!   [`experiment`], [`urlstate`] (the page's URL hash, decoded against an allow-list), [`lesson`]
//!   (lessons for a lecture: steps, their settings and the claims their captions make),
//!   [`crossval`] and [`bootstrap`] (validation on data the fit did not see), [`identify`] (own
//!   data), [`samples`], [`studies`];
//! - figures: [`figures`] (every chart drawn with plotters: SVG natively, a canvas in the page),
//!   and [`schema`] (the names, labels and limits the faces show, gathered from their rules);
//! - the faces, which never import each other: the WebAssembly boundary (`wasm`, compiled for
//!   `wasm32` only: the lab module, feature `wasm-lab`, the default, and the own-data module,
//!   feature `wasm-own`, two packages built from this crate) and the command line (`cli`, on
//!   clap, compiled natively only). Both draw through [`figures`].
//!
//! ## References
//! - \[SY17\] P. E. E. Shwe, S. Yamamoto, "An Improvement on Data-Driven Pole Placement for State
//!   Feedback Control and Model Identification", Intelligent Control and Automation 8 (2017)
//!   139–153, doi:10.4236/ica.2017.83011.
//! - \[MVL03\] C. Moler, C. Van Loan, "Nineteen dubious ways to compute the exponential of a
//!   matrix, twenty-five years later", SIAM Review 45 (2003).
//! - \[DV92\] J. Demmel, K. Veselić, "Jacobi's method is more accurate than QR", SIAM J. Matrix
//!   Anal. Appl. 13 (1992).
//! - \[PR69\] B. N. Parlett, C. Reinsch, "Balancing a matrix for calculation of eigenvalues and
//!   eigenvectors", Numer. Math. 13 (1969) 293–304.
//! - \[MPW70\] R. S. Martin, G. Peters, J. H. Wilkinson, "The QR algorithm for real Hessenberg
//!   matrices", Numer. Math. 14 (1970) 219–231.
//! - \[GVL13\] G. H. Golub, C. F. Van Loan, Matrix Computations, 4th ed., Johns Hopkins
//!   University Press (2013), §7.5.
//! - \[Ack72\] J. Ackermann, "Der Entwurf linearer Regelungssysteme im Zustandsraum",
//!   Regelungstechnik 20 (1972) 297–300.
//! - \[Hey68\] M. Heymann, "Comments on pole assignment in multi-input controllable linear
//!   systems", IEEE Trans. Automatic Control 13 (1968) 748–749.
//! - \[KNV85\] J. Kautsky, N. K. Nichols, P. Van Dooren, "Robust pole assignment in linear state
//!   feedback", Int. J. Control 41 (1985) 1129–1155.
//! - \[BF60\] F. L. Bauer, C. T. Fike, "Norms and exclusion theorems", Numer. Math. 2 (1960)
//!   137–141.
//! - \[VHV91\] S. Van Huffel, J. Vandewalle, "The Total Least Squares Problem: Computational
//!   Aspects and Analysis", SIAM (1991).
//! - \[Zhe02\] W. X. Zheng, "A bias correction method for identification of linear dynamic
//!   errors-in-variables models", IEEE Trans. Automatic Control 47 (2002) 1142–1147.
//! - \[BM58\] G. E. P. Box, M. E. Muller, "A note on the generation of random normal deviates",
//!   Annals of Mathematical Statistics 29 (1958) 610–611.
//! - \[WRMD05\] J. C. Willems, P. Rapisarda, I. Markovsky, B. L. M. De Moor, "A note on
//!   persistency of excitation", Systems & Control Letters 54 (2005) 325–329.
//! - \[RFC4180\] Y. Shafranovich, "Common Format and MIME Type for Comma-Separated Values (CSV)
//!   Files", RFC 4180 (2005).
//! - \[BV21\] D. Blackman, S. Vigna, "Scrambled linear pseudorandom number generators", ACM TOMS
//!   47 (2021).
//! - \[CM02\] S. M. Cox, P. C. Matthews, "Exponential time differencing for stiff systems",
//!   J. Comput. Phys. 176 (2002) 430–455.
//! - \[HO10\] M. Hochbruck, A. Ostermann, "Exponential integrators", Acta Numerica 19 (2010)
//!   209–286.
//! - \[AMH11\] A. H. Al-Mohy, N. J. Higham, "Computing the action of the matrix exponential, with
//!   an application to exponential integrators", SIAM J. Sci. Comput. 33 (2011) 488–511.
//! - \[SW09\] B. Skaflestad, W. M. Wright, "The scaling and modified squaring method for matrix
//!   functions related to the exponential", Appl. Numer. Math. 59 (2009) 783–799.
//! - \[HNW93\] E. Hairer, S. P. Nørsett, G. Wanner, Solving Ordinary Differential Equations I:
//!   Nonstiff Problems, 2nd ed., Springer (1993).
#![warn(missing_docs)]
#![deny(clippy::float_cmp)]

pub mod bootstrap;
// The command line (clap) is native only: clap never enters the WebAssembly module.
#[cfg(not(target_arch = "wasm32"))]
pub mod cli;
pub mod config;
pub mod crossval;
pub mod dataset;
pub mod design;
pub mod error;
pub mod estimators;
pub mod experiment;
pub mod figures;
pub mod identify;
pub mod informativity;
pub mod integrator;
pub mod lesson;
pub mod linalg;
pub mod metrics;
pub mod prefilter;
pub mod records;
pub mod rng;
pub mod rig;
pub mod robot;
pub mod samples;
pub mod schema;
pub mod stats;
pub mod solver;
pub mod studies;
pub mod urlstate;
pub mod version;

#[cfg(all(target_arch = "wasm32", any(feature = "wasm-lab", feature = "wasm-own")))]
pub mod wasm;

pub use config::{preset, presets, Config, Preset, ValidConfig};
pub use error::{Error, Result};
pub use experiment::{run, Lab, RunResult};
pub use metrics::Metrics;
pub use solver::{solve_data, Factorization, Method, Solution};

pub use version::VERSION;
