//! A harness for profiling one experiment's solve stage under an instruction counter
//! (`valgrind --tool=callgrind`), where times on a shared machine are meaningless but counts
//! repeat. docs/performance.md ("Where the solve stage goes") has the commands and the results.
//!
//! `cargo run --release --example profile_solve -- [MODE] [ITERATIONS]`, MODE one of
//! - `solve` (the default): a `Lab` that has simulated the default experiment once runs it again
//!   `ITERATIONS` times with the noise seed alternating between 1 and 2, so that every run redoes
//!   the noise, the measured record and everything after them (every factorisation, solve and
//!   metric, the 2-step baseline and the informativity diagnostics) but not the simulation;
//! - `json`: as `solve`, and each result also serialised to JSON text (what the command line and
//!   the page's boundary add);
//! - `full`: fresh `Lab`s, so that each run also simulates;
//! - `parts`: single pieces of the stage on the default experiment's own data, `ITERATIONS`
//!   times each, each in its own function (`part_*`) so that callgrind counts them apart; some
//!   beside a leaner variant written here, to estimate what a change would save (see `parts`).
//!
//! The runs happen inside `measured`, so that callgrind can count them alone:
//! `--toggle-collect='profile_solve::measured*'`.

use std::hint::black_box;

use ddpp::config::Config;
use ddpp::experiment::Lab;
use ddpp::linalg::{eigenvalues, svd, svd_is_valid, Svd};
use ddpp::prefilter::moving_mean_into;
use ddpp::records::RowData;
use nalgebra::DMatrix;

#[derive(Clone, Copy, PartialEq)]
enum Mode {
    Solve,
    Json,
    Full,
    Parts,
}

/// The counted runs: `iterations` of `mode` after the set-up in `main`.
#[inline(never)]
fn measured(lab: &mut Lab, configs: &[Config; 2], mode: Mode, iterations: usize) -> usize {
    let mut bytes = 0;
    for i in 0..iterations {
        let cfg = &configs[i % 2];
        let result = if mode == Mode::Full { Lab::new().run(black_box(cfg)) } else { lab.run(black_box(cfg)) };
        match result {
            Ok(r) => {
                if mode == Mode::Json {
                    bytes += serde_json::to_string(&r).map(|s| s.len()).unwrap_or(0);
                }
                black_box(r);
            }
            Err(e) => eprintln!("run {i}: {e}"),
        }
    }
    bytes
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mode = match args.first().map(String::as_str) {
        None | Some("solve") => Mode::Solve,
        Some("json") => Mode::Json,
        Some("full") => Mode::Full,
        Some("parts") => Mode::Parts,
        Some(other) => {
            eprintln!("unknown mode {other:?}: solve, json, full or parts");
            std::process::exit(2);
        }
    };
    let iterations = match args.get(1).map(|s| s.parse::<usize>()) {
        None => 20,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("ITERATIONS must be a positive whole number");
            std::process::exit(2);
        }
    };
    if mode == Mode::Parts {
        parts(iterations);
        return;
    }
    let a = Config::default();
    let mut b = a.clone();
    b.experiment.seeds.noise = a.experiment.seeds.noise.wrapping_add(1);
    let configs = [b, a];
    let mut lab = Lab::new();
    // The simulation (noise only enters the data with feedback from the true state, the default),
    // and every lazily prepared table, before the counted runs.
    if let Err(e) = lab.run(&configs[1]) {
        eprintln!("set-up run: {e}");
        std::process::exit(1);
    }
    let before = lab.simulations;
    let bytes = measured(&mut lab, &configs, mode, iterations);
    if mode == Mode::Full {
        println!("{iterations} runs, each in a fresh lab (each simulates)");
    } else {
        println!("{iterations} runs, {} simulations in them, {bytes} bytes of JSON", lab.simulations - before);
    }
}

/// The rows and factors of one subsystem's window, as the pipeline builds them.
struct Window {
    x0: DMatrix<f64>,
    u0: DMatrix<f64>,
    ad: DMatrix<f64>,
    bd: DMatrix<f64>,
    a: DMatrix<f64>,
}

/// `[Χ_r 𝒰_r]` of eqs. (20)–(21) on the data factor `rd`, brought to its triangular factor: the
/// matrix whose SVD the TLS solve uses (the same construction as `reduced_factor` in
/// src/solver/factor.rs, repeated here because that one is private).
fn reduced(rd: &DMatrix<f64>, ad: &DMatrix<f64>, bd: &DMatrix<f64>, n: usize, m: usize) -> DMatrix<f64> {
    let q = rd.nrows();
    let k = (n + m) * n;
    let mut reduced = DMatrix::zeros(n * q, k + 1);
    for j in 0..n {
        for c in 0..(n + m) {
            let (s1, s2) = if c < n { (if c == j { 1.0 } else { 0.0 }, -ad[(j, c)]) } else { (0.0, bd[(j, c - n)]) };
            for r in 0..q {
                for s in 0..n {
                    reduced[(j * q + r, c * n + s)] = s1 * rd[(r, s)] + s2 * rd[(r, n + s)];
                }
            }
        }
        for r in 0..q {
            reduced[(j * q + r, k)] = (0..m).map(|s| rd[(r, 2 * n + s)] * bd[(j, s)]).sum();
        }
    }
    reduced.qr().r()
}

#[inline(never)]
fn part_rows(w: &Window, order: usize, times: usize) {
    for _ in 0..times {
        black_box(RowData::from_data(black_box(&w.x0), &w.u0, order, 0).ok());
    }
}

#[inline(never)]
fn part_chunk(rows: &RowData, times: usize) {
    for _ in 0..times {
        black_box(black_box(rows).chunk(0..rows.rows(), None));
    }
}

/// The chunk's factor from a plain copy of the rows instead of a view's `into_owned`.
#[inline(never)]
fn part_chunk_copied(rows: &RowData, times: usize) {
    for _ in 0..times {
        black_box(black_box(rows).matrix().clone().qr().r());
    }
}

#[inline(never)]
fn part_svd_checked(a: &DMatrix<f64>, times: usize) {
    for _ in 0..times {
        black_box(svd(black_box(a)).ok());
    }
}

#[inline(never)]
fn part_svd_nalgebra(a: &DMatrix<f64>, times: usize) {
    for _ in 0..times {
        black_box(black_box(a).clone().try_svd(true, true, 1e-15, 200));
    }
}

#[inline(never)]
fn part_svd_values_only(a: &DMatrix<f64>, times: usize) {
    for _ in 0..times {
        black_box(black_box(a).clone().try_svd(false, false, 1e-15, 200));
    }
}

#[inline(never)]
fn part_check(a: &DMatrix<f64>, d: &Svd, times: usize) {
    for _ in 0..times {
        black_box(svd_is_valid(black_box(a), d));
    }
}

#[inline(never)]
fn part_check_lean(a: &DMatrix<f64>, d: &Svd, times: usize) {
    for _ in 0..times {
        black_box(svd_is_valid_lean(black_box(a), d));
    }
}

/// The checks of `svd_is_valid` (src/linalg.rs) with the same tolerances, computed with fewer
/// operations: `UΣ` by scaling columns (not a product with a dense diagonal matrix), the
/// residual by one `gemm` into a copy of `A`, `‖G − I‖` summed in place (no identity matrix),
/// and the live columns of `U` copied only when some singular value is negligible. The Gram
/// matrices are products with an explicit transpose (nalgebra's `*` on dynamic matrices goes
/// through `matrixmultiply`; its `tr_mul` forms dot products one entry at a time).
fn svd_is_valid_lean(a: &DMatrix<f64>, d: &Svd) -> bool {
    let k = a.nrows().min(a.ncols());
    if d.s.len() != k || d.u.shape() != (a.nrows(), k) || d.v.shape() != (a.ncols(), k) {
        return false;
    }
    if d.s.iter().any(|s| !(s.is_finite() && *s >= 0.0)) || !d.u.iter().chain(d.v.iter()).all(|x| x.is_finite()) {
        return false;
    }
    let tol = 1e-11;
    let scale = a.norm().max(f64::MIN_POSITIVE);
    let mut us = d.u.clone();
    for (j, s) in d.s.iter().enumerate() {
        us.column_mut(j).scale_mut(*s);
    }
    let vt = d.v.transpose();
    let mut r = a.clone();
    r.gemm(-1.0, &us, &vt, 1.0);
    if r.norm() > tol * scale {
        return false;
    }
    let off_identity = |g: &DMatrix<f64>| -> f64 {
        let mut sum = 0.0;
        for j in 0..g.ncols() {
            for i in 0..g.nrows() {
                let e = g[(i, j)] - if i == j { 1.0 } else { 0.0 };
                sum += e * e;
            }
        }
        sum.sqrt()
    };
    if off_identity(&(&vt * &d.v)) > tol * k as f64 {
        return false;
    }
    let smax = d.s.first().copied().unwrap_or(0.0);
    let live: Vec<usize> = (0..k).filter(|&i| d.s[i] > 1e-13 * smax).collect();
    let gram = if live.len() == k {
        d.u.transpose() * &d.u
    } else {
        let ul = DMatrix::from_fn(a.nrows(), live.len(), |r, c| d.u[(r, live[c])]);
        ul.transpose() * &ul
    };
    off_identity(&gram) <= tol * k as f64
}

#[inline(never)]
fn part_eigenvalues(a: &DMatrix<f64>, times: usize) {
    for _ in 0..times {
        black_box(eigenvalues(black_box(a)).ok());
    }
}

#[inline(never)]
fn part_moving_mean(x: &[f64], order: usize, times: usize) -> Vec<f64> {
    let mut out = Vec::new();
    for _ in 0..times {
        out.clear();
        moving_mean_into(black_box(x), order, &mut out);
    }
    out
}

/// The moving mean of `moving_mean_into` for short orders, summed one shifted slice at a time:
/// every output is still `((x_j + x_{j+1}) + …)` in the same order from the same start as
/// `iter().sum()`, so the results are the same bit for bit, but each pass is a loop the
/// compiler vectorises.
#[inline(never)]
fn part_moving_mean_passes(x: &[f64], order: usize, times: usize) -> Vec<f64> {
    let mut out = Vec::new();
    let zero: f64 = std::iter::empty::<f64>().sum();
    for _ in 0..times {
        out.clear();
        let x = black_box(x);
        let len = x.len() + 1 - order;
        out.resize(len, zero);
        for i in 0..order {
            for (o, v) in out.iter_mut().zip(&x[i..i + len]) {
                *o += v;
            }
        }
        let scale = 1.0 / order as f64;
        for o in &mut out {
            *o *= scale;
        }
    }
    out
}

/// The pieces of the solve stage one by one, on the default experiment's data (see the module doc).
fn parts(times: usize) {
    let cfg = Config::default();
    let (Ok(v), Ok(record)) = (cfg.validate(), Lab::new().record(&cfg)) else {
        eprintln!("the default configuration does not run");
        std::process::exit(1);
    };
    let Ok(models) = ddpp::experiment::models(&v) else {
        eprintln!("no models");
        std::process::exit(1);
    };
    let w = &cfg.experiment.window;
    let order = cfg.solver.prefilter.order;
    for s in 0..2 {
        let (x0, u0) = ddpp::experiment::window_data(&record.measured, &record.inputs, s, w.start, w.length);
        let (ad, bd) = models.target[s].clone();
        let win = Window { x0, u0, ad, bd, a: models.truth[s].a.clone() };
        let (n, m) = (win.x0.nrows(), win.u0.nrows());
        part_rows(&win, order, times);
        let Ok(rows) = RowData::from_data(&win.x0, &win.u0, order, 0) else { continue };
        part_chunk(&rows, times);
        part_chunk_copied(&rows, times);
        let rd = rows.chunk(0..rows.rows(), None).r;
        let rf = reduced(&rd, &win.ad, &win.bd, n, m);
        let k = (n + m) * n;
        let chi = rf.view((0, 0), (k, k)).into_owned();
        for a in [&rf, &chi] {
            part_svd_checked(a, times);
            part_svd_nalgebra(a, times);
            part_svd_values_only(a, times);
            if let Ok(d) = svd(a) {
                part_check(a, &d, times);
                part_check_lean(a, &d, times);
                println!("sub{} {}×{}: check {} lean check {}", s + 1, a.nrows(), a.ncols(), svd_is_valid(a, &d), svd_is_valid_lean(a, &d));
            }
        }
        part_eigenvalues(&win.a, times);
        // The informativity's regressor singular values and the 2-step's, from two routes.
        for order in [1, order] {
            if let (Ok(info), Ok(ls)) = (ddpp::informativity::assess(&win.x0, &win.u0, order, &[]), ddpp::solver::least_squares_model(&win.x0, &win.u0, order)) {
                let gap = info.regressor_singular_values.iter().zip(&ls.regressor_singular_values).map(|(a, b)| (a - b).abs() / a.abs().max(f64::MIN_POSITIVE)).fold(0.0, f64::max);
                println!("sub{} M = {order}: regressor singular values, informativity against the 2-step fit: largest relative difference {gap:.1e}", s + 1);
            }
        }
        let channel: Vec<f64> = win.x0.row(0).iter().copied().collect();
        for order in [1, order] {
            let a = part_moving_mean(&channel, order, times);
            let b = part_moving_mean_passes(&channel, order, times);
            let same = a.len() == b.len() && a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits());
            println!("sub{} moving mean of order {order} over {} samples: slice passes equal bit for bit: {same}", s + 1, channel.len());
        }
    }
}
