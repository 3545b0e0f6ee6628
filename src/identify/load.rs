//! Loading a record for identification: a CSV text or the CLI's JSON, the request a file
//! suggests (its columns recognised by name), and default poles.


use super::request::{DatasetRequest, IdentifyInput, ScalingKind};
use crate::config::{from_value_with_path, matrix_from_ragged, parse_json};
use crate::dataset::{shorten, CsvOptions, Dataset};
use crate::design::Pole;
use crate::error::{Error, Result};
use crate::solver::{Method, MAX_STATES};

/// A file loaded for identification: the data and the request the file suggests.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The table.
    pub dataset: Dataset,
    /// `csv` or `json`.
    pub format: &'static str,
    /// A request to start from (columns recognised by name, the JSON's own settings).
    pub suggestion: DatasetRequest,
}

/// Reads a CSV text or the CLI's JSON (a text whose first character other than white space is
/// `{`) named `name`.
///
/// # Errors
/// The CSV errors of [`Dataset::from_csv`] (line and column); for JSON, a syntax error with line
/// and column or a field-named error of [`IdentifyInput`].
pub fn load(text: &str, name: &str, options: CsvOptions) -> Result<Loaded> {
    if text.trim_start_matches('\u{feff}').trim_start().starts_with('{') {
        if text.len() > crate::dataset::MAX_BYTES {
            return Err(Error::invalid(shorten(name), format!("is too large: {} bytes, more than the limit of {} MiB (MAX_BYTES)", text.len(), crate::dataset::MAX_BYTES / (1024 * 1024))));
        }
        let input: IdentifyInput = from_value_with_path(parse_json(text.trim_start_matches('\u{feff}'), "input")?, "input")?;
        let (dataset, suggestion) = from_input(&input, name)?;
        return Ok(Loaded { dataset, format: "json", suggestion });
    }
    let dataset = Dataset::from_csv(text, name, options)?;
    let suggestion = suggest(&dataset);
    Ok(Loaded { dataset, format: "csv", suggestion })
}

/// `n` distinct real poles spread over 0.35 … 0.65, a stable starting point for a data set with
/// nothing better to suggest.
pub fn default_poles(n: usize) -> Vec<Pole> {
    // Rounded to four decimals, so that the pole field shows 0.45, not 0.44999999999999996.
    (0..n).map(|j| Pole::Real(if n == 1 { 0.5 } else { ((0.35 + 0.3 * j as f64 / (n - 1) as f64) * 1e4).round() / 1e4 })).collect()
}

/// Whether a column name reads as time (`t`, `t_s`, `time`, `time (s)`, …).
fn is_time_name(name: &str) -> bool {
    let l = name.trim().to_ascii_lowercase();
    let base = l.trim_end_matches(['s', ']', ')', ' ', '[', '(', '_']).trim();
    matches!(base, "t" | "time" | "zeit") || matches!(l.as_str(), "t_s" | "time_s" | "t (s)" | "time (s)" | "t[s]" | "time [s]")
}

/// Whether a column name reads as an input (`u`, `u1`, `u_2`, `input…`, `force…`).
fn is_input_name(name: &str) -> bool {
    let l = name.trim().to_ascii_lowercase();
    let after_u = l.strip_prefix('u');
    matches!(after_u, Some(rest) if rest.is_empty() || rest.starts_with(|c: char| c.is_ascii_digit() || c == '_' || c == ' ' || c == '(' || c == '['))
        || l.starts_with("input")
}

/// The request a CSV data set suggests: the page's own export is recognised (subsystem 1 of the
/// robot, measured states, its default window, poles, method and prefilter); otherwise a time
/// column by name, inputs by name (`u…`, `input…`; else the last column) and every other
/// column a state (at most [`MAX_STATES`]).
pub fn suggest(data: &Dataset) -> DatasetRequest {
    let names = &data.columns;
    let time = names.iter().find(|c| is_time_name(c)).cloned();
    let mut request = DatasetRequest {
        states: Vec::new(),
        inputs: Vec::new(),
        time: time.clone(),
        sampling_period: None,
        start: 0,
        length: None,
        poles: None,
        ad: None,
        bd: None,
        target: None,
        method: Method::Tls,
        prefilter_order: 1,
        noise_std: None,
        validation: None,
        bootstrap: None,
        scaling: None,
        instrument_lag: None,
    };
    let robot: Vec<String> = crate::experiment::CSV_STATE_NAMES[..4].iter().map(|s| format!("{s}_meas")).collect();
    if robot.iter().all(|s| names.contains(s)) && names.iter().any(|c| c == "u1") {
        let c = crate::config::Config::default();
        request.states = robot;
        request.inputs = vec!["u1".into()];
        request.poles = Some(c.desired_poles.sub1.clone());
        request.method = c.solver.method;
        request.prefilter_order = c.solver.prefilter.selected_order();
        // The lab's TLS is the paper's, unscaled: the export reproduces its solves.
        request.scaling = Some(ScalingKind::None);
        request.start = c.experiment.window.start;
        request.length = Some(c.experiment.window.length).filter(|l| c.experiment.window.start + l < data.rows());
        return request;
    }
    let others: Vec<&String> = names.iter().filter(|c| Some(*c) != time.as_ref()).collect();
    let mut inputs: Vec<String> = others.iter().filter(|c| is_input_name(c)).map(|c| (*c).clone()).collect();
    if inputs.is_empty() {
        inputs.extend(others.last().map(|c| (*c).clone()));
    }
    let mut states: Vec<String> = others.iter().filter(|c| !inputs.contains(c)).map(|c| (*c).clone()).take(MAX_STATES).collect();
    if states.is_empty() && inputs.len() > 1 {
        states.push(inputs.remove(0));
    }
    inputs.truncate(states.len().max(1));
    request.poles = Some(default_poles(states.len()));
    request.states = states;
    request.inputs = inputs;
    request
}

/// The [`Dataset`] and request of the CLI's JSON input (columns `x1 … xn`, `u1 … um`; the
/// inputs' last row is empty).
///
/// # Errors
/// Field-named errors for malformed arrays, a missing target, or `u0` not one sample shorter
/// than `x0`.
pub fn from_input(input: &IdentifyInput, name: &str) -> Result<(Dataset, DatasetRequest)> {
    let x0 = matrix_from_ragged(&input.x0, "x0")?;
    let u0 = matrix_from_ragged(&input.u0, "u0")?;
    match (&input.ad, &input.bd, &input.poles) {
        (Some(_), Some(_), None) | (None, None, Some(_)) => {}
        _ => return Err(Error::invalid("ad", "and bd together, or poles alone, must be given")),
    }
    let (rows, n, m) = (x0.nrows(), x0.ncols(), u0.ncols());
    if n > MAX_STATES {
        return Err(Error::invalid("x0", format!("may have at most {MAX_STATES} states (got {n})")));
    }
    if m > n {
        return Err(Error::invalid("u0", format!("may have at most as many inputs as x0 has states, {n} (got {m}); B must have full column rank")));
    }
    if u0.nrows() + 1 != rows {
        return Err(Error::invalid("u0", format!("must be m×N with N = {} one fewer than the samples in x0 (got {}×{})", rows.saturating_sub(1), m, u0.nrows())));
    }
    let states: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
    let inputs: Vec<String> = (1..=m).map(|j| format!("u{j}")).collect();
    let mut values: Vec<Vec<f64>> = (0..n).map(|i| x0.column(i).iter().copied().collect()).collect();
    values.extend((0..m).map(|j| u0.column(j).iter().copied().chain(std::iter::once(f64::NAN)).collect()));
    let dataset = Dataset::from_columns(if name.is_empty() { "input" } else { name }, states.iter().chain(&inputs).cloned().collect(), values)?;
    let request = DatasetRequest {
        states,
        inputs,
        time: None,
        sampling_period: input.sampling_period,
        start: input.start,
        length: input.length,
        poles: input.poles.clone(),
        ad: input.ad.clone(),
        bd: input.bd.clone(),
        target: input.target,
        method: input.method,
        prefilter_order: input.prefilter_order,
        noise_std: input.noise_std.clone(),
        validation: input.validation.clone(),
        bootstrap: input.bootstrap.clone(),
        scaling: input.scaling,
        instrument_lag: input.instrument_lag,
    };
    Ok((dataset, request))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::validate_poles;
    use crate::linalg::C64;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn column_names_are_recognised_as_time_and_inputs() {
        for t in ["t", "t_s", "time", "Time (s)", "time [s]"] {
            assert!(is_time_name(t), "{t}");
        }
        for t in ["theta", "x1", "temperature"] {
            assert!(!is_time_name(t), "{t}");
        }
        for u in ["u", "u1", "u_2", "U3", "input voltage"] {
            assert!(is_input_name(u), "{u}");
        }
        for u in ["ux", "theta_w", "v1"] {
            assert!(!is_input_name(u), "{u}");
        }
    }

    #[test]
    fn default_poles_are_distinct_stable_and_n_of_them() {
        for n in 1..=12 {
            let p: Vec<C64> = default_poles(n).iter().map(|q| q.to_complex()).collect();
            assert!(validate_poles(&p, n, "poles").is_ok());
        }
    }
}
