//! Every estimator on one record: LS, TLS, BC-LS, mixed LS–TLS, W-TLS, IV and the two-step
//! baseline, for each prefilter order, from the data factor of that order
//! ([`crate::records::Chunk`]). The main solve, each cross-validation fold and each bootstrap
//! resample go through this one loop ([`Suite::solve`]); the solves of a whole record, order by
//! order, go through [`Suite::solve_ids`], which the lab's run, the comparison of every
//! estimator and own-data identification share. [`SolveOutcome`] is how each of them reports
//! an answer.
//!
//! **Equilibration.** The TLS variants (TLS, mixed LS–TLS, W-TLS) are not invariant to the
//! units of the data: TLS weighs an error of 1 rad/s like an error of 1 rad. With
//! [`Suite::scaling`] set, they are solved on the data with every state and input channel scaled
//! to unit RMS ([`Factorization::equilibration`]) and answer in the original units; LS, BC-LS and
//! IV do not depend on it (the scaling is a change of variables of η for them).

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::config::rows_of;
use crate::error::{Error, Result};
use crate::informativity::Informativity;
use crate::linalg::C64;
use crate::records::{Chunk, RowData};
use crate::solver::{least_squares_from_factor, two_step_on, Factorization, LeastSquaresModel, Method, Scaling, Sizes, Solution, METHODS};

/// The estimators to run and what they share: target, poles, noise levels, scaling.
#[derive(Debug, Clone)]
pub struct Suite<'a> {
    /// Target `Ad`.
    pub ad: &'a DMatrix<f64>,
    /// Target `Bd`.
    pub bd: &'a DMatrix<f64>,
    /// Desired poles (the two-step baseline places them).
    pub poles: &'a [C64],
    /// σ per state for BC-LS and W-TLS; `Err` with the reason when unavailable.
    pub noise_std: std::result::Result<&'a [f64], &'a str>,
    /// σ for mixed LS–TLS (noise-free states at 0).
    pub mixed_std: std::result::Result<&'a [f64], &'a str>,
    /// Equilibration of the TLS variants: `None` solves them unscaled (the paper); `Some(None)`
    /// scales each factor by its own RMS; `Some(Some(s))` uses the fixed scaling `s` (a bootstrap
    /// resample keeps that of the whole record).
    pub scaling: Option<Option<&'a Scaling>>,
    /// The methods to run, in order (default: every one of [`METHODS`]).
    pub methods: &'a [Method],
    /// A known solution of the target's exact equations (target "data", see
    /// [`crate::solver::Witness`]), for the words of a multi-input reachability refusal.
    pub witness: Option<&'a crate::solver::Witness>,
}

/// One estimator's answer.
#[derive(Debug, Clone)]
pub struct Solved {
    /// The method.
    pub method: Method,
    /// Its prefilter order.
    pub order: usize,
    /// Its solution, or why there is none.
    pub result: Result<Solution>,
}

/// A label such as `TLS+PF` for `method` at prefilter `order`.
pub fn label(method: Method, order: usize) -> String {
    if order > 1 {
        format!("{}+PF", method.label())
    } else {
        method.label().to_string()
    }
}

/// Which solve: its method and prefilter order (1 = none).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SolveId {
    /// The method.
    pub method: Method,
    /// Prefilter order M (1 = none).
    pub prefilter_order: usize,
}

impl SolveId {
    /// Its label, `TLS+PF` and the like ([`label`]).
    pub fn label(self) -> String {
        label(self.method, self.prefilter_order)
    }
}

/// Every method of `methods` at each prefilter order of `orders`, order by order.
pub fn every_solve(methods: &[Method], orders: &[usize]) -> Vec<SolveId> {
    orders.iter().flat_map(|&prefilter_order| methods.iter().map(move |&method| SolveId { method, prefilter_order })).collect()
}

/// The data of one prefilter order of a record as the solves see it: its rows and, when it was
/// assessed, its informativity (which the solves' diagnostics carry).
#[derive(Debug, Clone, Copy)]
pub struct OrderData<'r> {
    /// The rows of eq. (15) after the prefilter, at their order.
    pub rows: &'r RowData,
    /// The informativity of the window at that order.
    pub informativity: Option<&'r Informativity>,
}

/// The answer of one solve as it is reported: the gain, the transformation, the identified model
/// and their poles, with `details` of the report that ran it (the lab's judgement against the
/// true plant, [`crate::experiment::RunDetails`]; own data's fit to the record,
/// [`crate::identify::FitDetails`]). Serialised flat: the fields of `details` sit beside `f`,
/// `t`, `a`, `b`, and are read through the outcome (`outcome.metrics`).
///
/// `Serialize` is written out ([`OutcomeDetails`]) rather than derived with `flatten`, whose
/// map-building serialiser is compiled once per serialiser into the size-budgeted lab module.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SolveOutcome<D> {
    /// Gain F (m × n).
    pub f: Vec<Vec<f64>>,
    /// Transformation T (n × n; the identity for 2-step).
    pub t: Vec<Vec<f64>>,
    /// Identified Â (n × n).
    pub a: Vec<Vec<f64>>,
    /// Identified B̂ (n × m).
    pub b: Vec<Vec<f64>>,
    /// Closed-loop poles under F: the achieved `eig(A + B F)` with the true (A, B) in the lab,
    /// `eig(Â + B̂ F)` on own data.
    pub closed_loop_poles: Vec<[f64; 2]>,
    /// Identified open-loop poles `eig(Â)`.
    pub model_poles: Vec<[f64; 2]>,
    /// What the report adds.
    #[serde(flatten)]
    pub details: D,
}

/// The fields a report adds to a [`SolveOutcome`], serialised beside F, T, Â, B̂ and the poles, in
/// declaration order, with the names and skips their `serde` attributes would give.
pub trait OutcomeDetails {
    /// How many fields [`OutcomeDetails::serialize_fields`] writes or skips.
    const FIELDS: usize;
    /// Writes the fields into the outcome's struct serialiser.
    ///
    /// # Errors
    /// The serialiser's.
    fn serialize_fields<S: serde::ser::SerializeStruct>(&self, s: &mut S) -> std::result::Result<(), S::Error>;
}

impl<D: OutcomeDetails> Serialize for SolveOutcome<D> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut s = serializer.serialize_struct("SolveOutcome", 6 + D::FIELDS)?;
        s.serialize_field("f", &self.f)?;
        s.serialize_field("t", &self.t)?;
        s.serialize_field("a", &self.a)?;
        s.serialize_field("b", &self.b)?;
        s.serialize_field("closedLoopPoles", &self.closed_loop_poles)?;
        s.serialize_field("modelPoles", &self.model_poles)?;
        self.details.serialize_fields(&mut s)?;
        s.end()
    }
}

impl<D> SolveOutcome<D> {
    /// The outcome of `solution` with the poles given as `[re, im]` pairs.
    pub fn new(solution: &Solution, closed_loop_poles: Vec<[f64; 2]>, model_poles: Vec<[f64; 2]>, details: D) -> SolveOutcome<D> {
        SolveOutcome { f: rows_of(&solution.f), t: rows_of(&solution.t), a: rows_of(&solution.a), b: rows_of(&solution.b), closed_loop_poles, model_poles, details }
    }
}

impl<D> std::ops::Deref for SolveOutcome<D> {
    type Target = D;
    fn deref(&self) -> &D {
        &self.details
    }
}

impl<D> std::ops::DerefMut for SolveOutcome<D> {
    fn deref_mut(&mut self) -> &mut D {
        &mut self.details
    }
}

impl Suite<'_> {
    /// The default method list.
    pub const ALL: &'static [Method] = &METHODS;

    /// Runs every method of the suite on one data factor of prefilter order `order` with
    /// `transitions` transitions behind it. `reach_model` is the least-squares model the
    /// multi-input reachability check uses (`None`: no check, as a resample keeps the main
    /// decision).
    pub fn solve(
        &self,
        chunk: &Chunk,
        order: usize,
        transitions: usize,
        informativity: Option<Informativity>,
        reach_model: Option<&dyn Fn() -> Result<LeastSquaresModel>>,
    ) -> Vec<Solved> {
        let n = self.ad.nrows();
        let m = self.bd.ncols();
        let sizes = Sizes { n, m, samples: transitions, order, rows: chunk.rows };
        let fact = Factorization::from_chunk(chunk, sizes, self.ad, self.bd, informativity.clone(), reach_model, self.witness);
        let scaled: Option<Result<Factorization>> = match (&fact, self.scaling) {
            (Ok(f), Some(fixed)) => Some(match fixed {
                Some(s) => f.scaled(s),
                None => f.scaled(&f.equilibration()),
            }),
            (Err(e), Some(_)) => Some(Err(e.clone())),
            (_, None) => None,
        };
        let tls_fact = |fact: &Result<Factorization>| -> Result<Factorization> {
            match &scaled {
                Some(s) => s.clone(),
                None => fact.clone(),
            }
        };
        let mut model: Option<Result<LeastSquaresModel>> = None;
        self.methods
            .iter()
            .map(|&method| {
                let result = match method {
                    Method::TwoStep => {
                        let lsm = model.get_or_insert_with(|| least_squares_from_factor(chunk, n, m)).clone();
                        lsm.and_then(|lsm| two_step_on(lsm, self.poles, order, chunk.rows, informativity.clone()))
                    }
                    Method::Ls | Method::Iv => fact.as_ref().map_err(Clone::clone).and_then(|f| f.solve(method)),
                    Method::Tls => tls_fact(&fact).and_then(|f| f.solve(method)),
                    Method::Bcls => noisy(&fact, self.noise_std, method),
                    Method::Wtls => noisy(&tls_fact(&fact), self.noise_std, method),
                    Method::Mixed => noisy(&tls_fact(&fact), self.mixed_std, method),
                };
                Solved { method, order, result }
            })
            .collect()
    }

    /// Runs the solves `ids`, in their order, on the data of one record with `transitions`
    /// transitions: the rows of each prefilter order are factorised once for every method at
    /// that order (`data` holds one [`OrderData`] per order). This is the loop behind the lab's
    /// run ([`crate::experiment`]), the comparison of every estimator
    /// ([`crate::studies::compare`]) and own-data identification ([`crate::identify`]).
    /// `reach_model` is as for [`Suite::solve`]. A solve whose order has no data fails.
    pub fn solve_ids(&self, data: &[OrderData], transitions: usize, ids: &[SolveId], reach_model: Option<&dyn Fn() -> Result<LeastSquaresModel>>) -> Vec<Solved> {
        let mut orders: Vec<usize> = Vec::new();
        for id in ids {
            if !orders.contains(&id.prefilter_order) {
                orders.push(id.prefilter_order);
            }
        }
        let mut solved: Vec<Solved> = Vec::with_capacity(ids.len());
        for order in orders {
            let methods: Vec<Method> = ids.iter().filter(|id| id.prefilter_order == order).map(|id| id.method).collect();
            match data.iter().find(|d| d.rows.order() == order) {
                Some(d) => {
                    let suite = Suite { methods: &methods, ..self.clone() };
                    let chunk = d.rows.chunk(0..d.rows.rows(), Some(0));
                    solved.extend(suite.solve(&chunk, order, transitions, d.informativity.cloned(), reach_model));
                }
                None => solved.extend(methods.iter().map(|&method| Solved { method, order, result: Err(Error::Internal(format!("no data rows of prefilter order {order}"))) })),
            }
        }
        ids.iter()
            .map(|id| {
                let i = solved.iter().position(|s| s.method == id.method && s.order == id.prefilter_order);
                match i {
                    Some(i) => solved.swap_remove(i),
                    None => Solved { method: id.method, order: id.prefilter_order, result: Err(Error::Internal("a solve went missing".into())) },
                }
            })
            .collect()
    }
}

fn noisy(fact: &Result<Factorization>, std: std::result::Result<&[f64], &str>, method: Method) -> Result<Solution> {
    let f = fact.as_ref().map_err(Clone::clone)?;
    match std {
        Ok(s) => f.solve_with_noise(method, s),
        Err(why) => Err(Error::Data(format!("{} needs the noise levels: {why}", method.label()))),
    }
}

/// `[Â B̂]` of a solution, n × (n + m).
pub fn theta(sol: &Solution) -> DMatrix<f64> {
    let (n, m) = (sol.a.nrows(), sol.b.ncols());
    let mut t = DMatrix::zeros(n, n + m);
    t.view_mut((0, 0), (n, n)).copy_from(&sol.a);
    t.view_mut((0, n), (n, m)).copy_from(&sol.b);
    t
}
