//! What a request reads from a record: the window of its columns (checked for missing and
//! oversized values), the sampling period and the time column's spacing, the target pair, the
//! validation record and the noise levels.

use nalgebra::DMatrix;

use super::report::NoiseReport;
use super::request::{DatasetRequest, IdentifyTarget};
use super::NOISE_FREE_FRACTION;
use crate::config::matrix_from_rows;
use crate::dataset::{shorten, Dataset};
use crate::design::{canonical_pair, place_multi, validate_poles};
use crate::error::{Error, Num, Result, Sig};
use crate::records::Segment;
use crate::solver::{estimate_noise, least_squares_model, Witness, MAX_STATES};

/// Relative spread of the time steps above which a time column counts as not uniform (0.1 %).
pub const UNIFORM_TOLERANCE: f64 = 1e-3;

/// Builds the target pair for data `x0` (n × (N+1)), `u0` (m × N) from explicit `ad`/`bd` or
/// desired poles; target "data" comes with its witness `(T, F) = (I, F0)` (see [`Witness`]).
pub(super) type Target = (IdentifyTarget, DMatrix<f64>, DMatrix<f64>, Option<Witness>);

pub(super) fn target_pair(request: &DatasetRequest, x0: &DMatrix<f64>, u0: &DMatrix<f64>) -> Result<Target> {
    let n = x0.nrows();
    let m = u0.nrows();
    match (&request.ad, &request.bd, &request.poles) {
        (Some(ad), Some(bd), None) => {
            if let Some(kind) = request.target.filter(|k| *k != IdentifyTarget::Explicit) {
                return Err(Error::invalid("target", format!("is \"{}\" but ad and bd are given: give poles for a built target", kind.name())));
            }
            Ok((IdentifyTarget::Explicit, matrix_from_rows(ad, n, n, "ad")?, matrix_from_rows(bd, n, m, "bd")?, None))
        }
        (None, None, Some(p)) => {
            let p: Vec<_> = p.iter().map(|q| q.to_complex()).collect();
            validate_poles(&p, n, "poles")?;
            let kind = request.target.unwrap_or(if m == 1 { IdentifyTarget::Canonical } else { IdentifyTarget::Data });
            match kind {
                IdentifyTarget::Canonical if m == 1 => {
                    let (ad, bd) = canonical_pair(&p);
                    Ok((kind, ad, bd, None))
                }
                IdentifyTarget::Canonical => Err(Error::invalid(
                    "target",
                    format!("\"canonical\" needs one input (there are {m}): use \"data\", or give ad and bd"),
                )),
                IdentifyTarget::Data => {
                    // Unfiltered, like the reachability check the solve runs on it.
                    let model = least_squares_model(x0, u0, 1)?;
                    let (a, b) = (model.a, model.b);
                    let f0 = place_multi(&a, &b, &p).map_err(|e| Error::invalid("target", format!("\"data\" failed: the least-squares model of the data: {e}")))?;
                    let ad = &a + &b * &f0;
                    Ok((kind, ad, b, Some(Witness { t: DMatrix::identity(n, n), f: f0 })))
                }
                IdentifyTarget::Explicit => Err(Error::invalid("target", "\"explicit\" needs ad and bd instead of poles")),
            }
        }
        _ => Err(Error::invalid("ad", "and bd together, or poles alone, must be given")),
    }
}

/// A list of column names for messages (at most 12, then "…").
pub(super) fn column_list(names: &[String]) -> String {
    let mut shown: Vec<String> = names.iter().take(12).map(|c| shorten(c)).collect();
    if names.len() > 12 {
        shown.push("…".into());
    }
    shown.join(", ")
}

/// Resolves column names to indices, naming `field` in errors.
fn resolve(data: &Dataset, names: &[String], field: &str, limit: usize, taken: &[(usize, &str)]) -> Result<Vec<usize>> {
    if names.is_empty() {
        return Err(Error::invalid(field, format!("must name at least one column (the columns are: {})", column_list(&data.columns))));
    }
    if names.len() > limit {
        return Err(Error::invalid(field, format!("may name at most {limit} columns (got {})", names.len())));
    }
    let mut out = Vec::with_capacity(names.len());
    for name in names {
        let index = data
            .column_index(name)
            .ok_or_else(|| Error::invalid(field, format!("names \"{}\", which is not a column (the columns are: {})", shorten(name), column_list(&data.columns))))?;
        if out.contains(&index) {
            return Err(Error::invalid(field, format!("names \"{}\" twice", shorten(name))));
        }
        if let Some((_, role)) = taken.iter().find(|(i, _)| *i == index) {
            return Err(Error::invalid(field, format!("names \"{}\", which is already the {role}", shorten(name))));
        }
        out.push(index);
    }
    Ok(out)
}

/// Largest magnitude of a recorded value: the decompositions square sums of up to
/// [`crate::dataset::MAX_ROWS`] values, which overflow well before `f64::MAX`.
pub const MAX_MAGNITUDE: f64 = 1e100;

/// Refuses a value of the window (`channels × samples`, rows of the record from `start`)
/// beyond [`MAX_MAGNITUDE`], naming its column and row.
fn check_magnitude(window: &DMatrix<f64>, names: &[String], start: usize) -> Result<()> {
    if let Some(pos) = window.iter().position(|x| x.abs() > MAX_MAGNITUDE) {
        let (channel, k) = (pos % window.nrows(), pos / window.nrows());
        let name = names.get(channel).map(String::as_str).unwrap_or("?");
        return Err(Error::invalid(
            name,
            format!(
                "row {}: {} is too large to compute with (at most {} in magnitude); rescale the column",
                start + k,
                Num(window[(channel, k)]),
                Sig(MAX_MAGNITUDE, 1)
            ),
        ));
    }
    Ok(())
}

/// The sampling period of a request and where it came from, with warnings about the time column.
pub(super) fn sampling_period(data: &Dataset, request: &DatasetRequest, time_index: Option<usize>, start: usize, length: usize, warnings: &mut Vec<String>) -> Result<(f64, String, Option<Vec<f64>>)> {
    let given = match request.sampling_period {
        Some(h) if h.is_finite() && h > 0.0 => Some(h),
        Some(h) => return Err(Error::invalid("samplingPeriod", format!("must be a positive number of seconds (got {})", crate::error::Num(h)))),
        None => None,
    };
    let times = match time_index {
        Some(c) => Some(data.values(c, start, length + 1, "the time column in the window")?.to_vec()),
        None => None,
    };
    let from_time = times.as_ref().and_then(|t| {
        let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        if steps.is_empty() {
            return None;
        }
        steps.sort_by(f64::total_cmp);
        let median = steps[steps.len() / 2];
        let name = request.time.as_deref().unwrap_or("time");
        let (lo, hi) = (steps[0], steps[steps.len() - 1]);
        if lo.is_nan() || lo <= 0.0 {
            warnings.push(format!("the time column {} does not increase everywhere in the window (smallest step {} s)", shorten(name), Sig(lo, 3)));
        } else if (hi - lo) > UNIFORM_TOLERANCE * median.abs() {
            warnings.push(format!(
                "the time column {} is not uniformly spaced in the window: steps range from {} s to {} s (median {} s); the method assumes one sampling period",
                shorten(name),
                Sig(lo, 4),
                Sig(hi, 4),
                Sig(median, 4)
            ));
        }
        // The span over the steps is the more accurate estimate when the steps are uniform
        // (printed times carry rounding in every step, not in the span).
        let span = (t[t.len() - 1] - t[0]) / steps.len() as f64;
        let h = if lo > 0.0 && (hi - lo) <= UNIFORM_TOLERANCE * median.abs() { span } else { median };
        (h > 0.0 && h.is_finite()).then_some(h)
    });
    Ok(match (given, from_time) {
        (Some(h), Some(ht)) => {
            if (h - ht).abs() > UNIFORM_TOLERANCE * h {
                warnings.push(format!("the given sampling period {} s differs from the time column's step {} s", Sig(h, 4), Sig(ht, 4)));
            }
            (h, "given".into(), times)
        }
        (Some(h), None) => (h, "given".into(), times),
        (None, Some(ht)) => (ht, format!("the steps of the time column {}", shorten(request.time.as_deref().unwrap_or("time"))), times),
        (None, None) => match data.comment_sampling_period {
            Some(h) => (h, "a comment in the file".into(), times),
            None => (1.0, "none given: times are sample numbers".into(), times),
        },
    })
}

/// The noise levels for the noise-aware estimators.
pub(super) fn noise_report(request: &DatasetRequest, x0: &DMatrix<f64>, u0: &DMatrix<f64>) -> Result<NoiseReport> {
    let n = x0.nrows();
    let given: Vec<Option<f64>> = match &request.noise_std {
        Some(v) if v.len() != n => {
            return Err(Error::invalid("noiseStd", format!("must hold {n} values, one per state, a number or null to estimate it (got {})", v.len())));
        }
        Some(v) => v.clone(),
        None => vec![None; n],
    };
    if let Some((i, s)) = given.iter().enumerate().find_map(|(i, s)| s.filter(|x| !(x.is_finite() && *x >= 0.0)).map(|x| (i, x))) {
        return Err(Error::invalid(format!("noiseStd[{i}]"), format!("must be a non-negative standard deviation (got {})", crate::error::Num(s))));
    }
    let estimated: Vec<bool> = given.iter().map(Option::is_none).collect();
    if !estimated.iter().any(|&e| e) {
        let std: Vec<f64> = given.iter().map(|s| s.unwrap_or(0.0)).collect();
        return Ok(NoiseReport { mixed_std: std.clone(), std, estimated, estimate: None, error: None });
    }
    match estimate_noise(x0, u0) {
        Ok(est) if est.std.len() == n && est.std.iter().all(|s| s.is_finite()) => {
            let std: Vec<f64> = given.iter().zip(&est.std).map(|(g, e)| g.unwrap_or(*e)).collect();
            let top = std.iter().zip(&estimated).filter(|(_, e)| **e).map(|(s, _)| *s).fold(0.0, f64::max);
            let mixed_std = std.iter().zip(&estimated).map(|(s, e)| if *e && *s < NOISE_FREE_FRACTION * top { 0.0 } else { *s }).collect();
            Ok(NoiseReport { std, estimated, mixed_std, estimate: Some(est), error: None })
        }
        Ok(_) => Ok(NoiseReport { std: Vec::new(), estimated, mixed_std: Vec::new(), estimate: None, error: Some("the noise estimate is not finite".into()) }),
        Err(e) => Ok(NoiseReport { std: Vec::new(), estimated, mixed_std: Vec::new(), estimate: None, error: Some(format!("the noise could not be estimated: {e}")) }),
    }
}

/// The window of a [`Dataset`] a request names: `(x0, u0, start, length, state and input
/// column indices)`.
pub(super) fn window_of(data: &Dataset, request: &DatasetRequest, time_index: Option<usize>) -> Result<(DMatrix<f64>, DMatrix<f64>, usize, usize)> {
    let taken_time: Vec<(usize, &str)> = time_index.map(|i| (i, "time column")).into_iter().collect();
    let states = resolve(data, &request.states, "states", MAX_STATES, &taken_time)?;
    let mut taken = taken_time.clone();
    taken.extend(states.iter().map(|&i| (i, "a state")));
    let inputs = resolve(data, &request.inputs, "inputs", states.len(), &taken)?;
    let (n, m) = (states.len(), inputs.len());
    let rows = data.rows();
    if rows < 2 {
        return Err(Error::invalid(&data.name, format!("has {rows} data row; at least two samples are needed")));
    }
    let last = rows - 1;
    if request.start >= last {
        return Err(Error::invalid("start", format!("must be below {last}, the last row but one (the data have {rows} rows, numbered from 0; got {})", request.start)));
    }
    let length = match request.length {
        Some(0) => return Err(Error::invalid("length", "must be at least 1 transition")),
        Some(l) => {
            if request.start.checked_add(l).is_none_or(|end| end > last) {
                return Err(Error::invalid(
                    "length",
                    format!("with start {} reaches past the last row {last} (at most {} transitions; got {l})", request.start, last - request.start),
                ));
            }
            l
        }
        None => last - request.start,
    };
    let start = request.start;
    let why = format!("the window (rows {start} … {})", start + length);
    let mut x0 = DMatrix::zeros(n, length + 1);
    for (i, &c) in states.iter().enumerate() {
        for (k, v) in data.values(c, start, length + 1, &why)?.iter().enumerate() {
            x0[(i, k)] = *v;
        }
    }
    let mut u0 = DMatrix::zeros(m, length);
    for (j, &c) in inputs.iter().enumerate() {
        for (k, v) in data.values(c, start, length, &why)?.iter().enumerate() {
            u0[(j, k)] = *v;
        }
    }
    check_magnitude(&x0, &request.states, start)?;
    check_magnitude(&u0, &request.inputs, start)?;
    Ok((x0, u0, start, length))
}

/// The validation record of a second data set with the same columns: its whole length.
pub(super) fn validation_record(other: &Dataset, request: &DatasetRequest) -> Result<Segment> {
    let mut whole = request.clone();
    whole.start = 0;
    whole.length = None;
    whole.time = None;
    let (x0, u0, _, _) = window_of(other, &whole, None).map_err(|e| e.in_field("validation file"))?;
    Ok(Segment::new(x0, u0, 0))
}

/// Largest σ / RMS over the states (the noise-to-signal ratio the conditioning warning reads).
pub(super) fn noise_to_signal(noise: &NoiseReport, x0: &DMatrix<f64>) -> Option<f64> {
    if noise.std.len() != x0.nrows() {
        return None;
    }
    let cols = x0.ncols().max(1) as f64;
    noise
        .std
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let rms = (x0.row(i).norm_squared() / cols).sqrt();
            if rms > 0.0 {
                s / rms
            } else {
                0.0
            }
        })
        .fold(None, |acc: Option<f64>, v| Some(acc.map_or(v, |a| a.max(v))))
}
