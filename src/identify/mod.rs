//! Own data: data-driven pole placement of a recorded experiment (any n ≤ 12 states, m ≤ n
//! inputs), as the CLI's `ddpp identify` and the page's "Own data" tab use it.
//!
//! A record comes as CSV ([`crate::dataset`]) or as the CLI's JSON ([`IdentifyInput`]); either is
//! loaded into a [`Dataset`] with a suggested [`DatasetRequest`] ([`load`]). A request names the
//! state and input columns, the window, the sampling period, the desired poles and target, the
//! method, the prefilter order and (optionally) the measurement-noise levels. [`identify_dataset`]
//! then runs **every** estimator — LS, TLS, BC-LS, mixed LS–TLS, W-TLS and the two-step baseline,
//! each without and (for M > 1) with the prefilter — and reports the selected one as the main
//! result, with the informativity of the data ([`crate::informativity`]) and the residuals of the
//! data equations over time.
//!
//! The target `(Ad, Bd)` of eq. (7) is given explicitly, or built from desired poles:
//! - `canonical` (one input): the controllable canonical pair of the poles;
//! - `data` (any number of inputs; the default for several): a *reachable* target built from the
//!   same data, `Ad = Â + B̂ F0`, `Bd = B̂`, where `(Â, B̂)` is the least-squares model of the
//!   window without prefilter ([`least_squares_model`]) and `F0` places the poles on it
//!   ([`place_multi`]: the robust method of Kautsky, Nichols & Van Dooren, so `F0` is small and
//!   the target well conditioned even when no single input controls the plant). It comes with
//!   the known solution `(T, F) = (I, F0)` ([`Witness`]), so it is never called unreachable;
//!   it is refused, as ill-conditioned, only when its equations cannot be solved reliably.
//!
//! With several inputs an arbitrary explicit target is generically not reachable from the
//! plant (see [`crate::solver::reachability`]); such a solve is refused rather than
//! returning a wrong model.
//!
//! **Noise levels.** The three estimators beyond the paper need the standard deviation σ of the
//! white measurement noise on each state. Where the request gives none (or `null` for a state),
//! σ is estimated from the window by [`estimate_noise`] (the lag-1 covariance of the one-step
//! residuals, `E[r(k+1) r(k)ᵀ] = −AΣ`, iterated with bias-compensated least squares), and the
//! output says which σ were estimated. For mixed LS–TLS an estimated σ below
//! [`NOISE_FREE_FRACTION`] of the largest counts as noise-free (its columns exact).

pub mod advice;
pub mod validation;
mod data;
mod load;
mod report;
mod request;


pub use advice::{Advice, Recommendation};
pub use validation::{BootstrapRequest, EstimatorValidation, ModelLoop, PredictionSegment, PredictionSeries, Timed, ValidationKind, ValidationReport, ValidationRequest};
pub use data::{MAX_MAGNITUDE, UNIFORM_TOLERANCE};
pub use load::{default_poles, from_input, load, suggest, Loaded};
pub use report::{DataReport, EstimatorResult, FitDetails, IdentifyOutput, NoiseReport, Residuals, TargetPair, Verdict};
pub use request::{DatasetRequest, IdentifyInput, IdentifyTarget, OwnSettings, ScalingKind, MAX_INSTRUMENT_LAG};

use nalgebra::DMatrix;

use data::{column_list, noise_report, noise_to_signal, sampling_period, target_pair, validation_record, window_of};
use report::{poles_of, rms_rows, Filtered};
use crate::config::{from_value_with_path, parse_json, rows_of};
use crate::dataset::{shorten, Dataset};
use crate::error::{Error, Result, Sig};
use crate::experiment::pairs;
use crate::informativity::{assess, Informativity};
use crate::linalg::{eigenvalues, matlab_sort, C64};
use crate::estimators::{every_solve, label, theta, OrderData, SolveOutcome, Solved, Suite};
use crate::records::{check_prefilter_order, RowData, Segment};
use crate::solver::{least_squares_model, Method};

/// An estimated σ below this fraction of the largest estimated σ counts as noise-free for mixed
/// LS–TLS (the estimate of a noise-free state is rarely exactly zero).
pub const NOISE_FREE_FRACTION: f64 = 0.1;

/// `ddpp identify` on a JSON text.
///
/// # Errors
/// Field-named errors for malformed input (syntax errors with line and column); solver errors
/// for data that do not determine F.
pub fn identify_json(text: &str) -> Result<IdentifyOutput> {
    let input: IdentifyInput = from_value_with_path(parse_json(text, "input")?, "input")?;
    identify(&input)
}

/// Solves an [`IdentifyInput`].
///
/// # Errors
/// As [`identify_json`].
pub fn identify(input: &IdentifyInput) -> Result<IdentifyOutput> {
    let (dataset, request) = from_input(input, "input")?;
    identify_dataset(&dataset, &request)
}

/// Appends the informativity warnings to an error about data that do not determine the answer.
fn with_diagnosis(e: Error, info: Option<&Informativity>) -> Error {
    let Some(info) = info.filter(|i| !i.warnings.is_empty()) else { return e };
    let note = format!(" — diagnostics: {}", info.warnings.join("; "));
    match e {
        Error::Invalid { field, message } if field == "target" => Error::Invalid { field, message: format!("{message}{note}") },
        Error::Data(m) => Error::Data(format!("{m}{note}")),
        Error::NoSolution(m) => Error::NoSolution(format!("{m}{note}")),
        Error::Numerical(m) => Error::Numerical(format!("{m}{note}")),
        other => other,
    }
}

/// Runs every estimator on a [`Dataset`] for `request` and reports the requested one as the main
/// result (see the module doc), validated as the request asks ([`validation`]; by default 5-fold
/// cross-validation), with the bootstrap, the warnings and the recommended solve.
///
/// # Errors
/// Field-named errors for unknown or repeated columns, a window outside the data, a missing value
/// in the window (naming its line and column), a bad sampling period, poles, target, order,
/// noise levels or validation settings; the main solve's own error when it fails (with the
/// informativity warnings appended when the data cannot determine the answer).
pub fn identify_dataset(data: &Dataset, request: &DatasetRequest) -> Result<IdentifyOutput> {
    identify_with(data, request, None, &mut |_, _| {})
}

/// [`identify_dataset`] with a second record to validate on (`validation.kind = "file"`) and a
/// progress report `progress(stage, fraction done)`.
///
/// # Errors
/// As [`identify_dataset`]; `validation.kind` is `"file"` without a record, or the record lacks
/// a column.
pub fn identify_with(data: &Dataset, request: &DatasetRequest, validation_data: Option<&Dataset>, progress: &mut dyn FnMut(&str, f64)) -> Result<IdentifyOutput> {
    let Prepared { start, length, order, lag, h, h_source, times, plan, vreq, mut warnings } = prepare(data, request, validation_data)?;
    let n = plan.training.x0.nrows();
    let rows = data.rows();
    let time_of = |k: usize| match &times {
        Some(t) => t.get(k).copied().unwrap_or(f64::NAN),
        None => (start + k) as f64 * h,
    };
    let training = &plan.training;
    let (tx0, tu0) = (&training.x0, &training.u0);

    let input_names: Vec<String> = request.inputs.iter().map(|s| shorten(s)).collect();
    let informativity = assess(tx0, tu0, 1, &input_names).ok();
    let informativity_prefiltered = if order > 1 { assess(tx0, tu0, order, &input_names).ok() } else { None };
    let diagnosed = |e: Error| with_diagnosis(e, informativity_prefiltered.as_ref().or(informativity.as_ref()));

    let (kind, ad, bd, witness) = target_pair(request, tx0, tu0).map_err(diagnosed)?;
    // The desired poles as given (what the two-step method places), or eig(Ad) of an explicit target.
    let target_poles: Vec<C64> = match &request.poles {
        Some(p) => p.iter().map(|q| q.to_complex()).collect(),
        None => {
            let mut e = eigenvalues(&ad).map_err(diagnosed)?;
            matlab_sort(&mut e);
            e
        }
    };
    let noise = noise_report(request, tx0, tu0)?;
    progress("identify", 0.05);

    // Every estimator on the fitted data, for M = 1 and the request's M.
    let orders: Vec<usize> = if order > 1 { vec![1, order] } else { vec![1] };
    let row_data: Vec<RowData> = orders.iter().map(|&o| RowData::new(training, o, lag)).collect::<Result<_>>()?;
    let equilibrate = request.scaling.unwrap_or_default() == ScalingKind::Equilibrate;
    let noise_why = noise.error.clone().unwrap_or_default();
    let suite = Suite {
        ad: &ad,
        bd: &bd,
        poles: &target_poles,
        noise_std: if noise.error.is_none() { Ok(&noise.std) } else { Err(&noise_why) },
        mixed_std: if noise.error.is_none() { Ok(&noise.mixed_std) } else { Err(&noise_why) },
        scaling: equilibrate.then_some(None),
        methods: Suite::ALL,
        witness: witness.as_ref(),
    };
    let reach = || least_squares_model(tx0, tu0, 1);
    let order_data: Vec<OrderData> =
        row_data.iter().map(|rows| OrderData { rows, informativity: if rows.order() == 1 { informativity.as_ref() } else { informativity_prefiltered.as_ref() } }).collect();
    let solutions: Vec<Solved> = suite.solve_ids(&order_data, training.transitions(), &every_solve(suite.methods, &orders), Some(&reach));
    let labels: Vec<String> = solutions.iter().map(|s| label(s.method, s.order)).collect();
    let main_index = solutions.iter().position(|s| s.method == request.method && s.order == order).ok_or_else(|| Error::Internal("the main solve is missing".into()))?;
    let main = match &solutions[main_index].result {
        Ok(sol) => sol.clone(),
        Err(e) => return Err(diagnosed(e.clone())),
    };
    // Data that cannot determine the answer give none, whatever a solver returns on them (a
    // scaled TLS can return a "solution" of rank-deficient data).
    if let Some(info) = [&informativity, &informativity_prefiltered].into_iter().flatten().find(|i| i.regressor_rank < i.regressor_rank_needed) {
        return Err(Error::Data(format!("{} — the solves are not reported", info.warnings.first().cloned().unwrap_or_else(|| "the data cannot determine the answer".into()))));
    }
    let main_theta = theta(&main);
    let ls_index = solutions.iter().position(|s| s.method == Method::Ls && s.order == 1);
    let ls_theta = ls_index.and_then(|i| solutions[i].result.as_ref().ok()).map(theta);
    progress("validate", 0.2);

    // Validation on data the fits did not see.
    let fold_solutions = if plan.kind == ValidationKind::Folds { validation::fold_solutions(&row_data, &suite, &plan, true) } else { Vec::new() };
    let evaluations = evaluations_of(&plan, &solutions, &fold_solutions);
    let vmodels = validation::validation_models(&evaluations, &suite, vreq.all_models, &orders, lag);
    let checks = validation::evaluate(&labels, &evaluations, &vmodels, &target_poles, vreq.horizon, vreq.lags);
    // The fits that decide credibility: on the validation data, or in-sample without any.
    let fit_means = fit_means_of(&evaluations, &solutions, &checks, training, vreq.horizon);
    let credible = validation::credible(&labels, &fit_means, &solutions);
    progress("validate", 0.4);

    // Each gain on every credible model, and the evidence for the advice.
    let (evidence, cross_checks) = cross_check(&solutions, &labels, main_index, &credible, &checks, &target_poles, ls_theta.as_ref(), &request.states);
    let evidence_list: Vec<advice::Evidence> = evidence.iter().flatten().cloned().collect();
    let ls_uncertainty = least_squares_model(tx0, tu0, 1).ok().map(|l| l.relative_uncertainty);
    let context = advice::Context {
        validated: (plan.kind != ValidationKind::None).then_some(plan.description.as_str()),
        ls_uncertainty,
        noise_to_signal: noise_to_signal(&noise, tx0),
        target: kind.name(),
        coloured: ls_index.and_then(|i| checks.get(i)).and_then(|c| c.whiteness.as_ref()).is_some_and(|w| !w.white),
    };
    let recommendation = advice::recommend(&evidence_list, &context);
    let advice = advice::advise(&evidence_list, &context, &recommendation);

    // The bootstrap: each gain's spread on the validation model (or the LS model of the data).
    let reference = bootstrap_reference(&vmodels, tx0, tu0);
    let breq = request.bootstrap.clone().unwrap_or_default();
    let fixed_scaling = solutions.iter().find_map(|s| s.result.as_ref().ok().and_then(|sol| sol.diagnostics.scaling.clone()));
    let resample_suite = Suite { scaling: equilibrate.then_some(fixed_scaling.as_ref()), ..suite.clone() };
    let bootstrap = match &reference {
        Some((label_text, a, b)) => validation::bootstrap(&row_data, &resample_suite, &labels, (label_text, a, b), &target_poles, &breq, true, &mut |done, total| {
            progress("bootstrap", 0.4 + 0.6 * done as f64 / total.max(1) as f64)
        })?,
        None => None,
    };

    let validation_report = (plan.kind != ValidationKind::None).then(|| {
        // The main solve's predictions, and the recommended one's when it is another.
        let recommended = recommendation.label.as_ref().and_then(|l| labels.iter().position(|x| x == l)).filter(|&r| r != main_index);
        let valid_time = |k: usize| if plan.kind == ValidationKind::File { k as f64 * h } else { time_of(k) };
        validation_report_of(&plan, &vreq, &evaluations, &vmodels, &checks, &credible, &labels, std::iter::once(main_index).chain(recommended), &valid_time)
    });

    let filtered: Vec<(usize, Filtered)> = orders.iter().map(|&o| (o, Filtered::new(tx0, tu0, o))).collect();
    let estimators = estimator_results(&solutions, &labels, main_index, &main_theta, &filtered, (tx0, tu0), &evidence, &checks, &cross_checks);

    let e = filtered.iter().find(|(o, _)| *o == order).map(|(_, f)| f.residuals(&main.a, &main.b)).unwrap_or_else(|| Filtered::new(tx0, tu0, order).residuals(&main.a, &main.b));
    let residuals = Residuals {
        time: (0..e.ncols()).map(|j| time_of(training.first + j + order - 1)).collect(),
        // Column-major n × L is already residual-major: one copy.
        values: crate::experiment::Series { width: n, data: e.as_slice().to_vec() },
        rms: rms_rows(&e),
        prefilter_order: order,
    };
    for info in [&informativity, &informativity_prefiltered].into_iter().flatten() {
        let new: Vec<String> = info.warnings.iter().filter(|w| !warnings.contains(w)).cloned().collect();
        warnings.extend(new);
    }
    progress("done", 1.0);
    Ok(IdentifyOutput {
        f: rows_of(&main.f),
        t: rows_of(&main.t),
        a: rows_of(&main.a),
        b: rows_of(&main.b),
        target: TargetPair { kind, ad: rows_of(&ad), bd: rows_of(&bd) },
        singular_values: main.diagnostics.singular_values.clone(),
        label: label(request.method, order),
        method: request.method,
        prefilter_order: order,
        target_poles: pairs(&target_poles),
        closed_loop_poles: poles_of(&(&main.a + &main.b * &main.f)),
        model_poles: poles_of(&main.a),
        equilibration: if equilibrate { fixed_scaling } else { None },
        diagnostics: main.diagnostics,
        residuals,
        estimators,
        noise,
        informativity,
        informativity_prefiltered,
        data: DataReport {
            name: data.name.clone(),
            rows,
            states: request.states.clone(),
            inputs: request.inputs.clone(),
            time: request.time.clone(),
            start,
            length,
            sampling_period: h,
            sampling_period_source: h_source,
        },
        warnings,
        validation: validation_report,
        validation_note: plan.note.clone(),
        bootstrap,
        recommendation,
        advice,
        instrument_lag: lag,
    })
}

/// What each validation segment is checked with: every fold with the solves fitted without it,
/// a holdout or a second file with the solves of the whole training part.
fn evaluations_of<'a>(plan: &'a validation::Plan, solutions: &'a [Solved], fold_solutions: &'a [Vec<Solved>]) -> Vec<validation::Evaluation<'a>> {
    match plan.kind {
        ValidationKind::Folds => fold_solutions
            .iter()
            .zip(&plan.validation)
            .enumerate()
            .map(|(f, (sols, data))| validation::Evaluation { fold: Some(f), solutions: std::borrow::Cow::Borrowed(sols.as_slice()), data })
            .collect(),
        ValidationKind::Holdout | ValidationKind::File => {
            plan.validation.iter().map(|data| validation::Evaluation { fold: None, solutions: std::borrow::Cow::Borrowed(solutions), data }).collect()
        }
        ValidationKind::None => Vec::new(),
    }
}

/// Each solve's mean one-step fit (%) that decides its credibility: on the validation data, or
/// in-sample on the training part when nothing validates.
fn fit_means_of(evaluations: &[validation::Evaluation<'_>], solutions: &[Solved], checks: &[EstimatorValidation], training: &Segment, horizon: usize) -> Vec<Option<f64>> {
    if evaluations.is_empty() {
        solutions
            .iter()
            .map(|s| s.result.as_ref().ok().and_then(|sol| crate::crossval::fits(&sol.a, &sol.b, std::slice::from_ref(training), horizon).ok()).map(|f| f.mean_one_step()))
            .collect()
    } else {
        checks.iter().map(|c| c.fits.as_ref().map(|f| f.mean_one_step())).collect()
    }
}

/// The model the bootstrap's gains are judged on: the validation model, or the least-squares
/// model of the fitted data; with its description.
fn bootstrap_reference(vmodels: &[validation::NamedModel], tx0: &DMatrix<f64>, tu0: &DMatrix<f64>) -> Option<(String, DMatrix<f64>, DMatrix<f64>)> {
    match vmodels.iter().find(|v| v.fold.is_none() && v.label == "the validation model") {
        Some(v) => Some((v.label.clone(), v.a.clone(), v.b.clone())),
        None => least_squares_model(tx0, tu0, 1).ok().map(|l| ("the least-squares model of the fitted data".to_string(), l.a, l.b)),
    }
}

/// The checked request on its record: the window, the sampling period and what the fit and its
/// validation take (the first stage of [`identify_with`]).
struct Prepared {
    /// First row of the window and its length in transitions.
    start: usize,
    length: usize,
    /// The prefilter order M and the instruments' lag.
    order: usize,
    lag: usize,
    /// The sampling period, where it came from, and the time column's values when there is one.
    h: f64,
    h_source: String,
    times: Option<Vec<f64>>,
    /// What is fitted and what validates it, and the request's validation settings.
    plan: validation::Plan,
    vreq: ValidationRequest,
    /// The data's warnings so far.
    warnings: Vec<String>,
}

/// Resolves the request's columns and window on `data` and checks every setting that does not
/// need a solve, before any work is done.
fn prepare(data: &Dataset, request: &DatasetRequest, validation_data: Option<&Dataset>) -> Result<Prepared> {
    let time_index = match &request.time {
        Some(name) => Some(data.column_index(name).ok_or_else(|| {
            Error::invalid("time", format!("names \"{}\", which is not a column (the columns are: {})", shorten(name), column_list(&data.columns)))
        })?),
        None => None,
    };
    let (x0, u0, start, length) = window_of(data, request, time_index)?;
    let order = request.prefilter_order;
    check_prefilter_order("prefilterOrder", order, length)?;
    let lag = request.instrument_lag.unwrap_or(crate::records::DEFAULT_INSTRUMENT_LAG);
    if lag > MAX_INSTRUMENT_LAG {
        return Err(Error::invalid("instrumentLag", format!("must be between 0 and {MAX_INSTRUMENT_LAG} samples (got {lag})")));
    }
    if let Some(v) = &request.validation {
        validation::check_request(v)?;
    }
    if let Some(b) = &request.bootstrap {
        validation::check_bootstrap(b)?;
    }
    let mut warnings = data.warnings.clone();
    let (h, h_source, times) = sampling_period(data, request, time_index, start, length, &mut warnings)?;
    let vreq = request.validation.clone().unwrap_or_default();
    let file = match (vreq.kind, validation_data) {
        (ValidationKind::File, Some(other)) => Some(validation_record(other, request)?),
        _ => None,
    };
    let window = Segment::new(x0, u0, 0);
    let plan = validation::plan(&vreq, request.validation.is_some(), &window, file, order, &|k| start + k)?;
    Ok(Prepared { start, length, order, lag, h, h_source, times, plan, vreq, warnings })
}

/// The validation's report: the plan's description and sizes, every estimator's checks, and the
/// predictions of the solves `shown` (indices into `labels`) over time `valid_time(k)`.
#[allow(clippy::too_many_arguments)]
fn validation_report_of(
    plan: &validation::Plan,
    vreq: &ValidationRequest,
    evaluations: &[validation::Evaluation<'_>],
    vmodels: &[validation::NamedModel],
    checks: &[EstimatorValidation],
    credible: &[validation::NamedModel],
    labels: &[String],
    shown: impl Iterator<Item = usize>,
    valid_time: &dyn Fn(usize) -> f64,
) -> ValidationReport {
    let mut predictions = Vec::new();
    for (i, label) in shown.filter_map(|i| labels.get(i).map(|l| (i, l))) {
        predictions.extend(validation::prediction(i, label, evaluations, vreq.horizon, valid_time));
    }
    ValidationReport {
        kind: plan.kind,
        description: plan.description.clone(),
        folds: evaluations.len(),
        horizon: vreq.horizon,
        transitions: plan.validation.iter().map(Segment::transitions).sum(),
        models: vmodels.iter().map(|v| v.label.clone()).collect(),
        estimators: checks.to_vec(),
        credible: credible.iter().map(|c| c.label.clone()).collect(),
        predictions,
    }
}

/// Each solved gain on every credible model, beside its own checks on the validation data: the
/// loops it was checked on (`cross_checks`, one list per solve) and the evidence the advice
/// reads (`None` for a failed solve).
#[allow(clippy::too_many_arguments)]
fn cross_check(
    solutions: &[Solved],
    labels: &[String],
    main_index: usize,
    credible: &[validation::NamedModel],
    checks: &[EstimatorValidation],
    target_poles: &[C64],
    ls_theta: Option<&DMatrix<f64>>,
    states: &[String],
) -> (Vec<Option<advice::Evidence>>, Vec<Vec<ModelLoop>>) {
    let mut evidence = Vec::with_capacity(solutions.len());
    let mut cross_checks = Vec::with_capacity(solutions.len());
    for (i, s) in solutions.iter().enumerate() {
        let Ok(sol) = &s.result else {
            cross_checks.push(Vec::new());
            evidence.push(None);
            continue;
        };
        let cross: Vec<ModelLoop> = credible
            .iter()
            .filter_map(|c| c.closed_loop(&sol.f, target_poles).ok().map(|cl| ModelLoop { model: c.label.clone(), fold: None, closed_loop: cl }))
            .collect();
        let check = checks.get(i);
        let loops: Vec<&ModelLoop> = cross.iter().chain(check.into_iter().flat_map(|c| c.closed_loops.iter())).collect();
        let unstable_on: Vec<(String, f64)> = loops.iter().filter(|l| !l.closed_loop.stable).map(|l| (l.model.clone(), l.closed_loop.spectral_radius)).collect();
        let worst_radius = loops.iter().map(|l| l.closed_loop.spectral_radius).fold(0.0, f64::max);
        let own = format!("{}'s model", labels[i]);
        let checked_on = loops.iter().filter(|l| l.model != own).count();
        // The placement on every model it was checked on: its worst case.
        let pole_error = loops.iter().map(|l| l.closed_loop.pole_error).fold(f64::NAN, f64::max);
        let coloured = check
            .and_then(|c| c.whiteness.as_ref())
            .map(|w| w.states.iter().enumerate().filter(|(_, st)| !st.white).map(|(k, st)| (states.get(k).map(|x| shorten(x)).unwrap_or_default(), st.statistic, st.limit)).collect())
            .unwrap_or_default();
        let distance_from_ls = ls_theta.map(|l| (&theta(sol) - l).norm() / l.norm().max(f64::MIN_POSITIVE)).unwrap_or(f64::NAN);
        evidence.push(Some(advice::Evidence {
            label: labels[i].clone(),
            selected: i == main_index,
            method: s.method,
            solved: true,
            unstable_on,
            worst_radius,
            checked_on,
            pole_error,
            condition_t: sol.diagnostics.condition_t,
            distance_from_ls,
            coloured,
        }));
        cross_checks.push(cross);
    }
    (evidence, cross_checks)
}

/// Every estimator's entry of the report: its answer with its fit (or its error), its checks on
/// the validation data and on the credible models, and the verdict.
#[allow(clippy::too_many_arguments)]
fn estimator_results(
    solutions: &[Solved],
    labels: &[String],
    main_index: usize,
    main_theta: &DMatrix<f64>,
    filtered: &[(usize, Filtered)],
    (tx0, tu0): (&DMatrix<f64>, &DMatrix<f64>),
    evidence: &[Option<advice::Evidence>],
    checks: &[EstimatorValidation],
    cross_checks: &[Vec<ModelLoop>],
) -> Vec<EstimatorResult> {
    solutions
        .iter()
        .enumerate()
        .map(|(idx, s)| {
            let (error, outcome) = match &s.result {
                Err(e) => (Some(e.to_string()), None),
                Ok(sol) => {
                    let e = filtered.iter().find(|(o, _)| *o == s.order).map(|(_, f)| f.residuals(&sol.a, &sol.b)).unwrap_or_else(|| Filtered::new(tx0, tu0, s.order).residuals(&sol.a, &sol.b));
                    let difference = (&theta(sol) - main_theta).norm() / main_theta.norm().max(f64::MIN_POSITIVE);
                    (
                        None,
                        Some(SolveOutcome::new(
                            sol,
                            poles_of(&(&sol.a + &sol.b * &sol.f)),
                            poles_of(&sol.a),
                            FitDetails {
                                residual_rms: rms_rows(&e),
                                condition_x: sol.diagnostics.condition_x.min(f64::MAX),
                                condition_t: if sol.diagnostics.condition_t.is_finite() { sol.diagnostics.condition_t } else { f64::MAX },
                                model_difference: if difference.is_finite() { difference } else { f64::MAX },
                                scaling: sol.diagnostics.scaling.clone(),
                            },
                        )),
                    )
                }
            };
            let verdict = evidence[idx].as_ref().map(|ev| Verdict {
                stable: ev.unstable_on.is_empty(),
                worst_radius: ev.worst_radius,
                unstable_on: ev.unstable_on.iter().map(|(m, _)| m.clone()).collect(),
                text: if ev.unstable_on.is_empty() {
                    format!("stable on every model it was checked on (largest spectral radius {})", Sig(ev.worst_radius, 4))
                } else {
                    format!("unstable on {}", ev.unstable_on.iter().map(|(m, r)| format!("{m} (ρ = {})", Sig(*r, 5))).collect::<Vec<_>>().join(", "))
                },
            });
            EstimatorResult {
                label: labels[idx].clone(),
                method: s.method,
                prefilter_order: s.order,
                selected: idx == main_index,
                error,
                outcome,
                validation: checks.get(idx).cloned(),
                cross_check: cross_checks.get(idx).cloned().unwrap_or_default(),
                verdict,
            }
        })
        .collect()
}
