//! The lab module (feature `wasm-lab`, the default; `pkg/ddpp.js`): the simulation and the
//! identification of the lab, the studies over seeds, the validation on the plant, the link
//! codec, and every chart drawn on a canvas or as SVG — the own-data charts too, from the chart
//! data the own-data module computes ([`crate::figures::spec`], [`draw_chart`], [`chart_svg`]).
//! It has no own-data exports (parsing, identification, validation, bootstrap): those are in
//! [`super::own`], a separate package that the page loads in a worker.
//!
//! The file, in order:
//! - the free functions: defaults, presets, the schema, the paper's table, poles, the link codec,
//!   fresh seeds;
//! - the studies: a worker's share (`runSeeds`, `sweepChunk`, `noiseValues`) and the accumulators
//!   that merge and draw them ([`MonteCarlo`], [`Sweep`]);
//! - [`PageLab`] (`Lab` in JavaScript), in one `impl` block per job: 1. running a configuration
//!   and the exports of its result; 2. drawing that result (pole maps, panels, the paper's
//!   figures); 3. the validation of its gains on the nonlinear robot, computed here or by a
//!   worker's lab and adopted;
//! - the charts the own-data worker computes and the page draws (`drawChart`, `chartSvg`).
//!
//! Every export is a few lines: deserialize → call the core → serialize. Values cross with
//! serde-wasm-bindgen in the CLI's camelCase shapes (see [`crate::config::Config`] and
//! [`crate::experiment::RunResult`]); time series cross as `Float64Array`s. Errors become
//! JavaScript `Error`s whose message names the field.

use serde::Serialize;
use wasm_bindgen::prelude::*;

use super::{float_array, internal, js_err, plain, refuse, set, to_js, to_json_text, value_from_js};

fn config_from_js(v: JsValue) -> Result<crate::config::Config, JsValue> {
    crate::config::Config::from_value(value_from_js(v, "config")?).map_err(js_err)
}

/// The default configuration (Table 2 column (d)).
#[wasm_bindgen]
pub fn defaults() -> Result<JsValue, JsValue> {
    to_js(&crate::config::Config::default())
}

/// The names, labels and limits the page shows and checks before it asks (see
/// [`crate::schema::schema_json`]): states, metrics, Table 2's rows, estimators, panels, the studies'
/// limits, the validation's ranges and the own-data file's limits. The page reads it once.
#[wasm_bindgen]
pub fn schema() -> Result<JsValue, JsValue> {
    js_sys::JSON::parse(&crate::schema::schema_json()).map_err(|_| internal("the schema is not JSON"))
}

/// A desired pole pair typed as a continuous mode (see [`crate::design::damped_pair`]): damping
/// ratio `zeta`, natural frequency `wn` (rad/s) or else the settling time `settling` (s), for the
/// sampling period `period` (s). Returns a `Float64Array` `[s1.re, s1.im, s2.re, s2.im, z1.re,
/// z1.im, z2.re, z2.im, ωn]` (no serde: the lab module's size); a bad value is refused naming
/// `damping.zeta`, `damping.wn` or `damping.settling`.
#[wasm_bindgen(js_name = dampedPair)]
pub fn damped_pair(zeta: f64, wn: Option<f64>, settling: Option<f64>, period: f64) -> Result<JsValue, JsValue> {
    let p = crate::design::damped_pair(zeta, wn, settling, period).map_err(js_err)?;
    let [s1, s2] = p.s;
    let [z1, z2] = p.z;
    Ok(float_array(&[s1.re, s1.im, s2.re, s2.im, z1.re, z1.im, z2.re, z2.im, p.wn]))
}

/// The six Table 2 presets `{id, label, description, config}`.
#[wasm_bindgen]
pub fn presets() -> Result<JsValue, JsValue> {
    to_js(&crate::config::presets())
}

/// The robot's parameters and presets as the page offers them, for `config`'s sampling period,
/// nominal divisor and initial gain: `{parameters: [{key, symbol, name, unit}], presets: [{id,
/// label, description, robot, initialGain, gainSource, trueSpectralRadius}]}`.
#[wasm_bindgen(js_name = robotPresets)]
pub fn robot_presets(config: JsValue) -> Result<JsValue, JsValue> {
    #[derive(Serialize)]
    struct Out {
        parameters: &'static [crate::robot::ParameterInfo],
        presets: Vec<crate::config::RobotSetting>,
    }
    let c = config_from_js(config)?;
    to_js(&Out { parameters: &crate::robot::PARAMETERS, presets: crate::config::robot_settings(&c).map_err(js_err)? })
}

/// The paper's Table 2 values as `{columns, metrics, values}`: `values[c][k]` is metric
/// `metrics[k]` (the order of [`crate::studies::METRICS`]) of column `columns[c]`.
#[wasm_bindgen(js_name = paperTable)]
pub fn paper_table() -> Result<JsValue, JsValue> {
    #[derive(Serialize)]
    struct Out {
        columns: Vec<&'static str>,
        metrics: Vec<&'static str>,
        values: Vec<Vec<f64>>,
    }
    to_js(&Out {
        columns: crate::config::COLUMNS.to_vec(),
        metrics: crate::studies::METRICS.to_vec(),
        values: crate::studies::PAPER.iter().map(|r| r.to_vec()).collect(),
    })
}

/// Parses a typed pole list (`0.5, 0.3+0.2i, 0.3-0.2i`) into `[[re, im], …]`, checking that it
/// has `count` self-conjugate poles inside the unit circle. Errors name `field`.
#[wasm_bindgen(js_name = parsePoles)]
pub fn parse_poles(text: &str, count: usize, field: &str) -> Result<JsValue, JsValue> {
    let p = crate::design::parse_poles(text, field).map_err(js_err)?;
    crate::design::validate_poles(&p, count, field).map_err(js_err)?;
    to_js(&crate::experiment::pairs(&p))
}

/// Validates a configuration; throws an `Error` naming the first bad field.
#[wasm_bindgen(js_name = validateConfig)]
pub fn validate_config(config: JsValue) -> Result<(), JsValue> {
    let c = config_from_js(config)?;
    c.validate().map(|_| ()).map_err(js_err)
}

/// A fresh random seed from the browser's `crypto.getRandomValues` (through getrandom), for the
/// "new" buttons; the page shows it so that the run can be reproduced.
#[wasm_bindgen(js_name = freshSeed)]
pub fn fresh_seed() -> Result<u32, JsValue> {
    crate::rng::fresh_seed().map_err(js_err)
}

/// Decodes a location hash into `{config, presetId}` against the configuration's allow-list
/// (see [`crate::urlstate`]); throws an `Error` naming the link or the setting.
#[wasm_bindgen(js_name = decodeHash)]
pub fn decode_hash(hash: &str) -> Result<JsValue, JsValue> {
    to_js(&crate::urlstate::decode_hash(hash).map_err(js_err)?)
}

/// The hash (without `#`) for a configuration: `preset=ID`, or its differences from the
/// defaults.
#[wasm_bindgen(js_name = encodeHash)]
pub fn encode_hash(config: JsValue, preset_id: Option<String>) -> Result<String, JsValue> {
    let c = config_from_js(config)?;
    crate::urlstate::encode_hash(&c, preset_id.as_deref()).map_err(js_err)
}

/// The metadata of [`crate::studies::Outcomes`] as it crosses to JavaScript (the numbers cross
/// separately, as a `Float64Array`).
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct OutcomesMeta {
    solves: Vec<crate::experiment::SolveId>,
    labels: Vec<String>,
    pole_counts: [usize; 2],
    indices: Vec<usize>,
    failed_runs: Vec<(usize, String)>,
}

fn outcomes_to_js(o: crate::studies::Outcomes) -> Result<JsValue, JsValue> {
    let meta = OutcomesMeta { solves: o.solves, labels: o.labels, pole_counts: o.pole_counts, indices: o.indices, failed_runs: o.failed_runs };
    let obj = to_js(&meta)?;
    set(&obj, "data", &float_array(&o.data))?;
    Ok(obj)
}

fn outcomes_from_js(meta: JsValue, data: &[f64]) -> Result<crate::studies::Outcomes, JsValue> {
    // The record as a worker sent it carries its numbers under `data`; they arrive separately.
    if meta.is_object() {
        let _ = js_sys::Reflect::delete_property(&js_sys::Object::from(meta.clone()), &JsValue::from_str("data"));
    }
    let m: OutcomesMeta = crate::config::from_value_with_path(value_from_js(meta, "outcomes")?, "outcomes").map_err(js_err)?;
    let o = crate::studies::Outcomes { solves: m.solves, labels: m.labels, pole_counts: m.pole_counts, indices: m.indices, failed_runs: m.failed_runs, data: data.to_vec() };
    if o.data.len() != o.indices.len() * o.record_width() {
        return Err(refuse("outcomes", format!("do not match their description (got {} numbers)", o.data.len())));
    }
    Ok(o)
}

fn vary_of(text: &str) -> Result<crate::studies::Vary, JsValue> {
    crate::studies::Vary::parse(text, "vary").map_err(js_err)
}

fn axis_of(text: &str) -> Result<crate::studies::SweepAxis, JsValue> {
    match text {
        "prefilterOrder" => Ok(crate::studies::SweepAxis::PrefilterOrder),
        "noiseScale" => Ok(crate::studies::SweepAxis::NoiseScale),
        other => Err(refuse("axis", format!("must be prefilterOrder or noiseScale (got \"{other}\")"))),
    }
}

/// Seeds `from .. to` of one worker's share: at most [`crate::studies::MAX_SEEDS`] of them.
fn check_seed_range(from: u32, to: u32) -> Result<(), JsValue> {
    if to < from || to - from > crate::studies::MAX_SEEDS as u32 {
        return Err(refuse("seeds", format!("must be a range FROM..TO of at most {} seeds (got {from}..{to})", crate::studies::MAX_SEEDS)));
    }
    Ok(())
}

/// The values of a sweep: at most [`crate::schema::MAX_SWEEP_VALUES`] of them.
fn check_values(values: &[f64]) -> Result<(), JsValue> {
    if values.len() > crate::schema::MAX_SWEEP_VALUES {
        return Err(refuse("values", format!("must hold at most {} values (got {})", crate::schema::MAX_SWEEP_VALUES, values.len())));
    }
    Ok(())
}

/// One worker's share of a Monte Carlo study: seeds `from .. to` of `config` varying `vary`
/// (`noise`, `excitation` or `both`), as `{solves, labels, poleCounts, indices, failedRuns,
/// data: Float64Array}` (see [`crate::studies::Outcomes`]).
#[wasm_bindgen(js_name = runSeeds)]
pub fn run_seeds(config: JsValue, vary: &str, from: u32, to: u32) -> Result<JsValue, JsValue> {
    let c = config_from_js(config)?;
    check_seed_range(from, to)?;
    outcomes_to_js(crate::studies::run_seeds(&c, vary_of(vary)?, from as usize..to as usize).map_err(js_err)?)
}

/// One worker's share of a sweep: seeds `from .. to` at every value of `values` along `axis`
/// (`prefilterOrder` or `noiseScale`); an array of records, one per value.
#[wasm_bindgen(js_name = sweepChunk)]
pub fn sweep_chunk(config: JsValue, axis: &str, values: Vec<f64>, from: u32, to: u32) -> Result<js_sys::Array, JsValue> {
    let c = config_from_js(config)?;
    check_seed_range(from, to)?;
    check_values(&values)?;
    let parts = crate::studies::sweep_chunk(&c, axis_of(axis)?, &values, from as usize..to as usize).map_err(js_err)?;
    let out = js_sys::Array::new();
    for o in parts {
        out.push(&outcomes_to_js(o)?);
    }
    Ok(out)
}

/// The values of a noise sweep, logarithmically spaced (the CLI's `--noise-scale LOW..HIGH:STEPS`).
#[wasm_bindgen(js_name = noiseValues)]
pub fn noise_values(low: f64, high: f64, steps: u32) -> Result<Vec<f64>, JsValue> {
    crate::studies::noise_values(low, high, steps as usize).map_err(js_err)
}

/// Collects a Monte Carlo study as its workers report, and summarises what has arrived.
#[wasm_bindgen]
pub struct MonteCarlo {
    config: crate::config::Config,
    vary: crate::studies::Vary,
    /// The seeds so far, taken in as they arrive (per seed only the metrics, and the poles of
    /// the cloud's seeds).
    all: Option<crate::studies::Tally>,
    /// The summary of `all`, kept for the drawings until more seeds arrive.
    summary: Option<crate::studies::MonteCarloResult>,
}

#[wasm_bindgen]
impl MonteCarlo {
    /// A study of `config` varying `vary`.
    #[wasm_bindgen(constructor)]
    pub fn new(config: JsValue, vary: &str) -> Result<MonteCarlo, JsValue> {
        let c = config_from_js(config)?;
        c.validate().map_err(js_err)?;
        Ok(MonteCarlo { config: c, vary: vary_of(vary)?, all: None, summary: None })
    }

    /// Adds a worker's record (`meta` as [`run_seeds`] returns it, its `data`); returns the
    /// number of seeds so far.
    pub fn add(&mut self, meta: JsValue, data: &[f64]) -> Result<u32, JsValue> {
        let o = outcomes_from_js(meta, data)?;
        let all = self.all.get_or_insert_with(|| crate::studies::Tally::empty(&o, crate::studies::CLOUD_SEEDS));
        all.add(&o).map_err(js_err)?;
        self.summary = None;
        Ok(all.seeds() as u32)
    }

    /// The summary of the seeds so far (the CLI's `montecarlo --json` shape).
    pub fn summary(&mut self) -> Result<JsValue, JsValue> {
        to_js(self.result()?)
    }
}

impl MonteCarlo {
    fn result(&mut self) -> Result<&crate::studies::MonteCarloResult, JsValue> {
        if self.summary.is_none() {
            let all = self.all.as_ref().ok_or_else(|| plain("no seeds yet"))?;
            self.summary = Some(crate::studies::montecarlo_result(&self.config, self.vary, all).map_err(js_err)?);
        }
        self.summary.as_ref().ok_or_else(|| internal("no summary"))
    }

    /// The summary (computed if need be), the lab's last run if it is of this study's
    /// configuration (its values are "this seed"), and whether Table 2's values are a fair mark.
    fn drawing<'a>(&'a mut self, lab: &'a PageLab) -> Result<(&'a crate::studies::MonteCarloResult, Option<&'a crate::experiment::RunResult>, bool), JsValue> {
        self.result()?;
        let mc = self.summary.as_ref().ok_or_else(|| internal("no summary"))?;
        let seed = lab.last.as_ref().filter(|(c, _)| *c == self.config).map(|(_, r)| r);
        Ok((mc, seed, crate::studies::is_paper_setting(&self.config)))
    }
}

#[wasm_bindgen]
impl MonteCarlo {
    /// Draws the distribution over the seeds of metric `k` (0 δλ(Ad), 1 ΔA, 2 ΔB, 3 δλ(A),
    /// 4 ΔG) of subsystem `sub`, a row per solve; the current run's values marked when `lab`'s
    /// last run is of this configuration, Table 2's when the setting is the paper's. Returns
    /// the layout.
    #[wasm_bindgen(js_name = drawDistribution)]
    pub fn draw_distribution(&mut self, canvas: web_sys::HtmlCanvasElement, sub: u32, k: u32, lab: &PageLab, dpr: f64) -> Result<JsValue, JsValue> {
        let (mc, seed, paper) = self.drawing(lab)?;
        let d = crate::figures::from_studies::distribution(mc, sub as usize, k as usize, seed, paper);
        let layout = on_canvas(canvas, |area| crate::figures::distribution::draw(area, &d, &crate::figures::Style::canvas(dpr)))?;
        to_js(&layout)
    }

    /// Draws the cloud of achieved poles eig(A + BF̂) of subsystem `sub` over the seeds against
    /// the desired poles (`zoom` to the clouds). Returns the layout.
    #[wasm_bindgen(js_name = drawCloud)]
    pub fn draw_cloud(&mut self, canvas: web_sys::HtmlCanvasElement, sub: u32, zoom: bool, dpr: f64) -> Result<JsValue, JsValue> {
        let c = crate::figures::from_studies::pole_cloud(self.result()?, sub as usize, zoom);
        let layout = on_canvas(canvas, |area| crate::figures::cloud::draw(area, &c, &crate::figures::Style::canvas(dpr)))?;
        to_js(&layout)
    }

    /// `montecarlo.svg` (the distributions) or `montecarlo-poles.svg` (the clouds), as the CLI's
    /// `montecarlo --svg` writes them.
    pub fn svg(&mut self, name: &str, lab: &PageLab) -> Result<String, JsValue> {
        let (mc, seed, paper) = self.drawing(lab)?;
        match name {
            "montecarlo.svg" => crate::figures::compose::montecarlo_figure(mc, seed, paper),
            "montecarlo-poles.svg" => crate::figures::compose::montecarlo_poles_figure(mc),
            other => return Err(refuse("name", format!("must be montecarlo.svg or montecarlo-poles.svg (got \"{other}\")"))),
        }
        .map_err(figure_err)
    }
}

/// Collects a sweep as its workers report, and summarises what has arrived.
#[wasm_bindgen]
pub struct Sweep {
    config: crate::config::Config,
    axis: crate::studies::SweepAxis,
    values: Vec<f64>,
    /// Per value, the seeds so far (their metrics only: a sweep draws no cloud).
    parts: Vec<Option<crate::studies::Tally>>,
    /// The summary of `parts`, kept for the drawings until more seeds arrive.
    summary: Option<crate::studies::SweepResult>,
}

#[wasm_bindgen]
impl Sweep {
    /// A sweep of `config` along `axis` over `values`.
    #[wasm_bindgen(constructor)]
    pub fn new(config: JsValue, axis: &str, values: Vec<f64>) -> Result<Sweep, JsValue> {
        let c = config_from_js(config)?;
        check_values(&values)?;
        let parts = vec![None; values.len()];
        Ok(Sweep { config: c, axis: axis_of(axis)?, values, parts, summary: None })
    }

    /// Adds a worker's record for value number `index`; refuses runs beyond
    /// [`crate::schema::MAX_SWEEP_RUNS`] in all.
    pub fn add(&mut self, index: u32, meta: JsValue, data: &[f64]) -> Result<(), JsValue> {
        let o = outcomes_from_js(meta, data)?;
        let n = self.parts.len();
        let runs = self.parts.iter().flatten().map(|t| t.seeds()).sum::<usize>() + o.indices.len();
        if runs > crate::schema::MAX_SWEEP_RUNS {
            return Err(refuse("seeds", format!("a sweep may run at most {} experiments, values × seeds (got {runs} or more)", crate::schema::MAX_SWEEP_RUNS)));
        }
        let slot = self.parts.get_mut(index as usize).ok_or_else(|| refuse("index", format!("must be below {n} (got {index})")))?;
        slot.get_or_insert_with(|| crate::studies::Tally::empty(&o, 0)).add(&o).map_err(js_err)?;
        self.summary = None;
        Ok(())
    }

    /// The summary of the seeds so far (the CLI's `sweep --json` shape).
    pub fn summary(&mut self) -> Result<JsValue, JsValue> {
        to_js(self.result()?)
    }

    /// Draws metric `k` (0 δλ(Ad), 1 ΔA, 4 ΔG, …) of subsystem `sub` along the sweep: median
    /// and 10–90 % band per solve, the best and the current setting marked. Returns the layout.
    pub fn draw(&mut self, canvas: web_sys::HtmlCanvasElement, sub: u32, k: u32, dpr: f64) -> Result<JsValue, JsValue> {
        let chart = crate::figures::from_studies::sweep_chart(self.result()?, sub as usize, k as usize);
        let layout = on_canvas(canvas, |area| crate::figures::sweep::draw(area, &chart, &crate::figures::Style::canvas(dpr)))?;
        to_js(&layout)
    }

    /// The sweep figure as SVG (what the CLI's `sweep --svg` writes).
    pub fn svg(&mut self) -> Result<String, JsValue> {
        crate::figures::compose::sweep_figure(self.result()?).map_err(figure_err)
    }
}

impl Sweep {
    fn result(&mut self) -> Result<&crate::studies::SweepResult, JsValue> {
        if self.summary.is_none() {
            let parts: Vec<&crate::studies::Tally> = self.parts.iter().map(|p| p.as_ref().ok_or_else(|| plain("sweep: a value has no seeds yet"))).collect::<Result<_, _>>()?;
            self.summary = Some(crate::studies::sweep_summary(&self.config, self.axis, &self.values, &parts).map_err(js_err)?);
        }
        self.summary.as_ref().ok_or_else(|| internal("no summary"))
    }
}

/// The page's lab, `Lab` in JavaScript: the core's caching pipeline ([`crate::experiment::Lab`])
/// with the last result on screen, for the figures, the exports and the validation on the plant.
/// Its exports come in three blocks, one per job (see the module's doc).
#[wasm_bindgen(js_name = Lab)]
pub struct PageLab {
    inner: crate::experiment::Lab,
    last: Option<(crate::config::Config, crate::experiment::RunResult)>,
    /// The last validation on the plant, of `last`.
    validation: Option<crate::studies::ValidationResult>,
}

// ---- Lab, job 1: running a configuration, and the exports of its result ----

#[wasm_bindgen(js_class = Lab)]
impl PageLab {
    /// A lab with empty caches.
    #[wasm_bindgen(constructor)]
    pub fn new() -> PageLab {
        PageLab { inner: crate::experiment::Lab::new(), last: None, validation: None }
    }

    /// Runs the pipeline for a configuration object (missing fields take their defaults, unknown
    /// fields are rejected) and returns the result object.
    pub fn run(&mut self, config: JsValue) -> Result<JsValue, JsValue> {
        let c = config_from_js(config)?;
        to_js(&self.inner.run(&c).map_err(js_err)?)
    }

    /// Runs the pipeline like [`PageLab::run`], but returns the time series as flat `Float64Array`s
    /// (sample-major: `states[k * 6 + i]` is state i at sample k; `inputs`, `excitation`: 2 per
    /// sample) instead of arrays of rows. Copying a typed array is a memcpy, where parsing
    /// ~15 000 numbers as JSON costs milliseconds: this is the call the page makes on every
    /// redraw. Everything else has the same shape as [`PageLab::run`].
    #[wasm_bindgen(js_name = runFast)]
    pub fn run_fast(&mut self, config: JsValue) -> Result<JsValue, JsValue> {
        let c = config_from_js(config)?;
        let r = self.inner.run(&c).map_err(js_err)?;
        let obj = run_to_js(&r)?;
        if self.last.as_ref().is_none_or(|(c0, r0)| *c0 != c || r0.subsystems != r.subsystems) {
            self.validation = None;
        }
        self.last = Some((c, r));
        Ok(obj)
    }

    fn last(&self) -> Result<&(crate::config::Config, crate::experiment::RunResult), JsValue> {
        self.last.as_ref().ok_or_else(|| plain("no result yet: run a configuration first"))
    }

    /// The last result in the CLI's `run` shape, as JSON text (the page's "result (JSON)" export).
    #[wasm_bindgen(js_name = resultJson)]
    pub fn result_json(&self) -> Result<String, JsValue> {
        let (_, r) = self.last()?;
        to_json_text(r)
    }

    /// The last record as CSV (see [`crate::experiment::RunResult::to_csv`]; the page's "data
    /// (CSV)" export).
    pub fn csv(&self) -> Result<String, JsValue> {
        let (c, r) = self.last()?;
        Ok(r.to_csv_for(c))
    }

    /// How many times the robot has been integrated (the cache's effect, for tests).
    pub fn simulations(&self) -> u32 {
        self.inner.simulations as u32
    }
}

/// Which panel a canvas shows.
fn panel<'a>(config: &crate::config::Config, run: &'a crate::experiment::RunResult, kind: &str, index: u32) -> Result<crate::figures::timeseries::TimeSeries<'a>, JsValue> {
    use crate::figures::from_run;
    let i = index as usize;
    match kind {
        "noise" if i < 6 => Ok(from_run::noise(run, config, i)),
        "excitation" if i < 2 => Ok(from_run::excitation(run, config, i)),
        "state" if i < 6 => Ok(from_run::response(run, config, i)),
        "noise" | "excitation" | "state" => Err(refuse("index", format!("must be a {kind} channel (got {index})"))),
        _ => Err(refuse("kind", format!("must be noise, excitation or state (got \"{kind}\")"))),
    }
}

/// Draws on `canvas` through the one type-erased backend (see [`crate::figures::surface`]), on a
/// cleared background.
fn on_canvas<T>(canvas: web_sys::HtmlCanvasElement, draw: impl FnOnce(&Area<'_>) -> Result<T, crate::figures::FigureError>) -> Result<T, JsValue> {
    let mut backend = plotters_canvas::CanvasBackend::with_canvas_object(canvas).ok_or_else(|| internal("the canvas has no 2D context"))?;
    let area = crate::figures::surface::area_over(&mut backend);
    area.fill(&crate::figures::palette::BACKGROUND).map_err(|e| internal(e.to_string()))?;
    draw(&area).map_err(figure_err)
}

type Area<'a> = plotters::drawing::DrawingArea<crate::figures::surface::DynBackend<'a>, plotters::coord::Shift>;

fn figure_err(e: crate::figures::FigureError) -> JsValue {
    internal(format!("drawing: {}", e.message))
}

// ---- Lab, job 2: drawing the last result ----

#[wasm_bindgen(js_class = Lab)]
impl PageLab {
    /// Draws the pole map of subsystem `sub` (0 or 1) of the last result on `canvas` (its
    /// backing store sized by the page for `dpr`); `zoom` to the poles' extent; `highlight` the
    /// index of a desired pole to ring (negative: none). Returns the layout `{plot, x, y,
    /// legend}` in device pixels, for dragging poles, with `unstable`: the achieved poles it
    /// marked as on or outside the unit circle (`[{label, re, im, modulus}]`). `previous` holds
    /// the poles before the last edit as `re, im` pairs, drawn as ghosts (empty: none);
    /// `markerScale` enlarges the markers (1: plain). The layout also carries `markerPx`, the
    /// selected solve's dot size in device pixels, and `ghosts`, how many ghosts were drawn.
    #[wasm_bindgen(js_name = drawPoleMap)]
    #[allow(clippy::too_many_arguments)]
    pub fn draw_pole_map(&self, canvas: web_sys::HtmlCanvasElement, sub: u32, zoom: bool, highlight: i32, dpr: f64, previous: &[f64], marker_scale: f64) -> Result<JsValue, JsValue> {
        let (_, r) = self.last()?;
        let ghosts: Vec<[f64; 2]> = previous.chunks_exact(2).map(|p| [p[0], p[1]]).filter(|p| p[0].is_finite() && p[1].is_finite()).collect();
        let mut map = crate::figures::from_run::pole_map(r, sub as usize);
        map.zoom = zoom;
        map.highlight = usize::try_from(highlight).ok();
        map.previous = &ghosts;
        map.marker_scale = marker_scale;
        let style = crate::figures::Style::canvas(dpr);
        let layout = on_canvas(canvas, |area| crate::figures::polemap::draw(area, &map, &style))?;
        let obj = to_js(&layout)?;
        set(&obj, "unstable", &to_js(&crate::figures::polemap::unstable_poles(&map))?)?;
        set(&obj, "markerPx", &JsValue::from_f64(map.selected_marker_px(&style)))?;
        set(&obj, "ghosts", &JsValue::from_f64(ghosts.len() as f64))?;
        Ok(obj)
    }

    /// Draws a time-series panel of the last result: `kind` is `noise` (state index), `excitation`
    /// (input index) or `state` (state index). Returns the layout, for hover readouts.
    #[wasm_bindgen(js_name = drawPanel)]
    pub fn draw_panel(&self, canvas: web_sys::HtmlCanvasElement, kind: &str, index: u32, dpr: f64) -> Result<JsValue, JsValue> {
        let (c, r) = self.last()?;
        let figure = panel(c, r, kind, index)?;
        let layout = on_canvas(canvas, |area| crate::figures::timeseries::draw(area, &figure, &crate::figures::Style::canvas(dpr)))?;
        to_js(&layout)
    }

    /// The same panel (or pole map: `kind` = `poles`, `index` = subsystem) as SVG of
    /// `width` × `height` CSS pixels, from the same drawing code (the page's "SVG" export).
    #[wasm_bindgen(js_name = panelSvg)]
    pub fn panel_svg(&self, kind: &str, index: u32, width: u32, height: u32, zoom: bool) -> Result<String, JsValue> {
        let (c, r) = self.last()?;
        let (w, h) = (width.clamp(100, 4000), height.clamp(100, 4000));
        let mut out = String::new();
        {
            let mut backend = plotters::prelude::SVGBackend::with_string(&mut out, (w, h));
            let area = crate::figures::surface::area_over(&mut backend);
            area.fill(&crate::figures::palette::BACKGROUND).map_err(|e| internal(e.to_string()))?;
            let style = crate::figures::Style::svg();
            if kind == "poles" {
                let mut map = crate::figures::from_run::pole_map(r, index as usize);
                map.zoom = zoom;
                crate::figures::polemap::draw(&area, &map, &style).map_err(figure_err)?;
            } else {
                crate::figures::timeseries::draw(&area, &panel(c, r, kind, index)?, &style).map_err(figure_err)?;
            }
            area.present().map_err(|e| internal(e.to_string()))?;
        }
        Ok(out)
    }

    /// One of the paper's figures of the last result as SVG (`fig2-noise.svg` …
    /// `fig5-poles.svg`; what `ddpp figures` writes).
    #[wasm_bindgen(js_name = figureSvg)]
    pub fn figure_svg(&self, name: &str) -> Result<String, JsValue> {
        use crate::figures::compose;
        let (c, r) = self.last()?;
        let draw = match name {
            "fig2-noise.svg" => compose::fig2_noise,
            "fig3-excitation.svg" => compose::fig3_excitation,
            "fig4-response.svg" => compose::fig4_response,
            "fig5-poles.svg" => compose::fig5_poles,
            other => return Err(refuse("name", format!("must be fig2-noise.svg, fig3-excitation.svg, fig4-response.svg or fig5-poles.svg (got \"{other}\")"))),
        };
        draw(r, c).map_err(figure_err)
    }
}

/// The analysis as plain objects, the time series as flat `Float64Array`s.
fn run_to_js(r: &crate::experiment::RunResult) -> Result<JsValue, JsValue> {
    {
        #[derive(Serialize)]
        #[serde(rename_all = "camelCase")]
        struct Analysis<'a> {
            subsystems: &'a [crate::experiment::SubsystemResult],
            selected: &'a str,
            selected_solve: crate::experiment::SolveId,
            warnings: &'a [String],
        }
        let obj = to_js(&Analysis { subsystems: &r.subsystems, selected: &r.selected, selected_solve: r.selected_solve, warnings: &r.warnings })?;
        let series = float_array;
        set(&obj, "time", &series(&r.time))?;
        set(&obj, "states", &series(&r.states.data))?;
        set(&obj, "measured", &series(&r.measured.data))?;
        set(&obj, "noise", &series(&r.noise.data))?;
        set(&obj, "inputs", &series(&r.inputs.data))?;
        set(&obj, "excitation", &series(&r.excitation.data))?;
        let pf = js_sys::Object::new();
        set(&pf, "order", &JsValue::from_f64(r.prefiltered.order as f64))?;
        set(&pf, "noiseTime", &series(&r.prefiltered.noise_time))?;
        set(&pf, "noise", &series(&r.prefiltered.noise.data))?;
        set(&pf, "excitationTime", &series(&r.prefiltered.excitation_time))?;
        set(&pf, "excitation", &series(&r.prefiltered.excitation.data))?;
        set(&obj, "prefiltered", &pf)?;
        set(&obj, "clipped", &to_js(&r.clipped)?)?;
        Ok(obj)
    }
}

impl Default for PageLab {
    fn default() -> Self {
        PageLab::new()
    }
}

// ---- charts computed elsewhere ----
// The own-data module (in the page's own-data worker) computes its charts as specifications
// (`crate::figures::spec`); the page draws them here, with the same chart code as every figure.

/// A chart specification from JavaScript: an object, or its JSON text (a large chart crosses
/// faster as text than element by element). Text is read into a `serde_json::Value` first, so
/// that the chart types are deserialised by one deserialiser (the value's) in this
/// size-budgeted module, not also by serde_json's text deserialiser.
fn chart_from_js(spec: JsValue) -> Result<crate::figures::spec::Chart, JsValue> {
    let value = match spec.as_string() {
        Some(text) => serde_json::from_str::<serde_json::Value>(&text).map_err(|e| refuse("chart", format!("is not valid: {e}")))?,
        None => value_from_js(spec, "chart")?,
    };
    let read = serde_json::from_value(value);
    let chart: crate::figures::spec::Chart = read.map_err(|e| refuse("chart", format!("is not valid: {e}")))?;
    chart.check().map_err(|e: String| refuse("chart", e.strip_prefix("chart ").unwrap_or(&e).to_string()))?;
    Ok(chart)
}

/// Draws a chart specification (see [`crate::figures::spec::Chart`]; an object or its JSON
/// text) on `canvas` (its backing store sized by the page for `dpr`). Returns the layout
/// `{plot, x, y, legend}` in device pixels, with `unstable`: the achieved poles a pole map
/// marked as on or outside the unit circle (`[{label, re, im, modulus}]`, empty for a time
/// series).
#[wasm_bindgen(js_name = drawChart)]
pub fn draw_chart(canvas: web_sys::HtmlCanvasElement, spec: JsValue, dpr: f64) -> Result<JsValue, JsValue> {
    let chart = chart_from_js(spec)?;
    let layout = on_canvas(canvas, |area| crate::figures::spec::draw(area, &chart, &crate::figures::Style::canvas(dpr)))?;
    let obj = to_js(&layout)?;
    set(&obj, "unstable", &to_js(&chart.unstable_poles())?)?;
    Ok(obj)
}

/// The same chart as SVG of `width` × `height` CSS pixels, from the same drawing code (the
/// page's "SVG" export).
#[wasm_bindgen(js_name = chartSvg)]
pub fn chart_svg(spec: JsValue, width: u32, height: u32) -> Result<String, JsValue> {
    crate::figures::spec::svg(&chart_from_js(spec)?, width, height).map_err(figure_err)
}

// ---- the robot tab's validation, computed elsewhere ----
// The page runs the gains on the nonlinear robot in a Web Worker (www/plantworker.js) with its
// own instance of the module: the worker's lab runs the configuration on screen again, asks for
// the plan (`validationPlan`) and computes one gain's trajectory at a time (`validateGain`,
// reporting each one done); the page's lab then takes the trajectories (`adoptValidation`) only
// if they belong to its own last result, and draws them as if it had computed them
// (`drawResponses`, `frameCount`, `drawRobot`, `validationSvg`). Without workers the page calls
// the same three on its own lab, a gain per slice between animation frames.

/// One run of a validation computed elsewhere, as it crosses back to the page (its trajectory
/// crosses separately, in one `Float64Array` for every run).
#[derive(serde::Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct TransferRun {
    label: String,
    kind: crate::studies::GainKind,
    gains: [Vec<f64>; 2],
    /// Samples of its trajectory (6 values each) in the shared array.
    samples: usize,
}

/// A validation computed elsewhere: what it was computed for, and its runs.
#[derive(serde::Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct ValidationTransfer {
    config: serde_json::Value,
    settings: crate::studies::ValidationSettings,
    runs: Vec<TransferRun>,
    skipped: Vec<(String, String)>,
}

fn validation_settings_from_js(settings: JsValue) -> Result<crate::studies::ValidationSettings, JsValue> {
    crate::config::from_value_with_path(value_from_js(settings, "validation")?, "validation").map_err(js_err)
}

/// The verdicts of a validation, in the shape [`PageLab::validate`] returns.
fn validation_summary(v: &crate::studies::ValidationResult) -> Result<JsValue, JsValue> {
    #[derive(Serialize)]
    #[serde(rename_all = "camelCase")]
    struct Run<'a> {
        label: &'a str,
        kind: crate::studies::GainKind,
        gains: &'a [Vec<f64>; 2],
        verdict: crate::studies::Verdict,
        /// [`crate::studies::model_reading`] of the verdict.
        reading: &'static str,
        samples: usize,
    }
    #[derive(Serialize)]
    #[serde(rename_all = "camelCase")]
    struct Summary<'a> {
        settings: crate::studies::ValidationSettings,
        samples: usize,
        runs: Vec<Run<'a>>,
        skipped: &'a [(String, String)],
    }
    let runs = v.runs.iter().map(|x| Run { label: &x.label, kind: x.kind, gains: &x.gains, verdict: x.verdict, reading: crate::studies::model_reading(&x.verdict), samples: x.states.len() }).collect();
    to_js(&Summary { settings: v.settings, samples: v.time.len(), runs, skipped: &v.skipped })
}

// ---- Lab, job 3: the validation of the last result's gains on the nonlinear robot ----

#[wasm_bindgen(js_class = Lab)]
impl PageLab {
    /// Every gain of the last result on the nonlinear robot (see
    /// [`crate::studies::validate_gains`]); `settings` as `{tiltDeg, horizon, boundDeg}`.
    /// Returns `{settings, samples, runs: [{label, kind, gains, verdict, samples}], skipped}`;
    /// the trajectories stay in the lab for [`PageLab::draw_responses`], [`PageLab::draw_robot`] and
    /// [`PageLab::validation_svg`].
    pub fn validate(&mut self, settings: JsValue) -> Result<JsValue, JsValue> {
        let (c, r) = self.last()?;
        let s = validation_settings_from_js(settings)?;
        let v = crate::studies::validate_gains(c, r, &s).map_err(js_err)?;
        // The trajectories stay here for the drawings; the page gets the verdicts.
        let obj = validation_summary(&v)?;
        self.validation = Some(v);
        Ok(obj)
    }

    fn validation(&self) -> Result<&crate::studies::ValidationResult, JsValue> {
        self.validation.as_ref().ok_or_else(|| plain("no validation yet: run validate first"))
    }

    /// Draws θb(t) of every gain of the last validation on the nonlinear robot; the linear
    /// model's response dashed for the labels in `dashed` (comma-separated). Returns the layout.
    #[wasm_bindgen(js_name = drawResponses)]
    pub fn draw_responses(&self, canvas: web_sys::HtmlCanvasElement, dashed: &str, dpr: f64) -> Result<JsValue, JsValue> {
        let labels: Vec<&str> = dashed.split(',').map(str::trim).filter(|l| !l.is_empty()).collect();
        let figure = crate::figures::from_studies::responses(self.validation()?, &labels);
        let layout = on_canvas(canvas, |area| crate::figures::responses::draw(area, &figure, &crate::figures::Style::canvas(dpr)))?;
        to_js(&layout)
    }

    /// The frames of an animation source: `experiment` (the samples of the last run's record)
    /// or `validation` (the samples of the horizon; with `run`, the samples of that run, which
    /// end just past its fall when the robot fell: the animation stops with the body down).
    #[wasm_bindgen(js_name = frameCount)]
    pub fn frame_count(&self, source: &str, run: Option<u32>) -> Result<u32, JsValue> {
        match (source, run) {
            ("experiment", _) => Ok(self.last()?.1.time.len() as u32),
            ("validation", None) => Ok(self.validation()?.time.len() as u32),
            ("validation", Some(k)) => self.validation()?.runs.get(k as usize).map(|r| r.states.len().max(1) as u32).ok_or_else(|| refuse("run", format!("must be a run of the validation (got {k})"))),
            (other, _) => Err(refuse("source", format!("must be experiment or validation (got \"{other}\")"))),
        }
    }

    /// Draws the robot animation (side view and top view) at sample `position` of `source`
    /// (`experiment`: the true states of the last run; `validation`: run `run` of the last
    /// validation); a fractional position interpolates between two samples. A position past the
    /// end shows the last sample.
    #[wasm_bindgen(js_name = drawRobot)]
    pub fn draw_robot(&self, canvas: web_sys::HtmlCanvasElement, source: &str, run: u32, position: f64, dpr: f64) -> Result<JsValue, JsValue> {
        use crate::figures::from_studies as fs;
        let (c, r) = self.last()?;
        let p = if position.is_finite() { position.clamp(0.0, u32::MAX as f64) } else { 0.0 };
        let (row, f) = (p.floor() as usize, p - p.floor());
        let frame_at = |k: usize| -> Result<crate::figures::robot_frame::RobotFrame, JsValue> {
            match source {
                "experiment" => Ok(fs::robot_frame(&r.states, &r.time, k, &c.robot)),
                "validation" => fs::validation_frame(self.validation()?, run as usize, k, &c.robot).ok_or_else(|| refuse("run", format!("must be a run of the validation (got {run})"))),
                other => Err(refuse("source", format!("must be experiment or validation (got \"{other}\")"))),
            }
        };
        let a = frame_at(row)?;
        let frame = if f > 0.0 { fs::between(&a, &frame_at(row + 1)?, f) } else { a };
        let layout = on_canvas(canvas, |area| crate::figures::robot_frame::draw(area, &frame, &crate::figures::Style::canvas(dpr)))?;
        to_js(&layout)
    }

    /// The validation figure as SVG (`validation.svg`, what the CLI's `validate --svg` writes):
    /// the responses, the linear ones dashed for `dashed`, and frames of the robot under `focus`
    /// (empty: the first that fell, or the first identified gain).
    #[wasm_bindgen(js_name = validationSvg)]
    pub fn validation_svg(&self, dashed: &str, focus: &str) -> Result<String, JsValue> {
        let (c, _) = self.last()?;
        let labels: Vec<&str> = dashed.split(',').map(str::trim).filter(|l| !l.is_empty()).collect();
        crate::figures::compose::validation_figure(self.validation()?, &labels, Some(focus).filter(|f| !f.is_empty()), &c.robot).map_err(figure_err)
    }

    fn validation_plan_of(&self, settings: JsValue) -> Result<crate::studies::ValidationPlan, JsValue> {
        let (c, r) = self.last()?;
        crate::studies::ValidationPlan::new(c, r, &validation_settings_from_js(settings)?).map_err(js_err)
    }

    /// What [`PageLab::validate`] would run for the last result, without running it: `{settings,
    /// samples, total, labels, skipped}` (`samples`: of the time axis; `total`: the gains, in the
    /// order of `labels`). Cheap; refuses bad settings as `validate` does, naming
    /// `validation.<field>`.
    #[wasm_bindgen(js_name = validationPlan)]
    pub fn validation_plan(&self, settings: JsValue) -> Result<JsValue, JsValue> {
        let plan = self.validation_plan_of(settings)?;
        #[derive(Serialize)]
        #[serde(rename_all = "camelCase")]
        struct Plan<'a> {
            settings: crate::studies::ValidationSettings,
            samples: usize,
            total: usize,
            labels: Vec<&'a str>,
            skipped: &'a [(String, String)],
        }
        let labels = (0..plan.len()).filter_map(|i| plan.label(i)).collect();
        to_js(&Plan { settings: *plan.settings(), samples: plan.samples() + 1, total: plan.len(), labels, skipped: plan.skipped() })
    }

    /// Gain number `index` of [`PageLab::validation_plan`] on the nonlinear robot: `{label, kind,
    /// gains, samples, states: Float64Array}` (6 states per sample, sample-major, until the end
    /// of the horizon or the fall). Keeps nothing: the page's lab takes the runs with
    /// [`PageLab::adopt_validation`].
    #[wasm_bindgen(js_name = validateGain)]
    pub fn validate_gain(&self, settings: JsValue, index: u32) -> Result<JsValue, JsValue> {
        let plan = self.validation_plan_of(settings)?;
        let run = plan.trajectory(index as usize).ok_or_else(|| refuse("index", format!("must be below {} (got {index})", plan.len())))?;
        #[derive(Serialize)]
        #[serde(rename_all = "camelCase")]
        struct Run<'a> {
            label: &'a str,
            kind: crate::studies::GainKind,
            gains: &'a [Vec<f64>; 2],
            samples: usize,
        }
        let obj = to_js(&Run { label: &run.label, kind: run.kind, gains: &run.gains, samples: run.states.len() / 6 })?;
        set(&obj, "states", &float_array(&run.states))?;
        Ok(obj)
    }

    /// Takes a validation computed elsewhere (by a worker's lab, from [`PageLab::validate_gain`]):
    /// `transfer` is `{config, settings, runs: [{label, kind, gains, samples}], skipped}`,
    /// `states` every run's trajectory one after the other, and `settings` the settings on
    /// screen. It must be of this lab's last result and of `settings`: the same configuration,
    /// the same settings, and runs that [`crate::studies::ValidationPlan::adopt`] finds to be
    /// this result's gains with their trajectories; otherwise it is refused (an `Error` saying
    /// what does not match) and the lab keeps what it had. Returns the verdicts as
    /// [`PageLab::validate`] does; the trajectories stay here for the drawings.
    #[wasm_bindgen(js_name = adoptValidation)]
    pub fn adopt_validation(&mut self, transfer: JsValue, states: &[f64], settings: JsValue) -> Result<JsValue, JsValue> {
        let on_screen = validation_settings_from_js(settings)?;
        let t: ValidationTransfer = crate::config::from_value_with_path(value_from_js(transfer, "validation result")?, "validation result").map_err(js_err)?;
        let config = crate::config::Config::from_value(t.config).map_err(|e| plain(&format!("validation result: its configuration is not valid: {e}")))?;
        let (c, r) = self.last()?;
        if config != *c {
            return Err(plain("validation result is of another configuration than the result on screen"));
        }
        if t.settings != on_screen {
            return Err(plain("validation result is of other settings than those on screen"));
        }
        let plan = crate::studies::ValidationPlan::new(c, r, &t.settings).map_err(js_err)?;
        let mut runs = Vec::with_capacity(t.runs.len());
        let mut rest = states;
        for run in t.runs {
            let n = run.samples.checked_mul(6).filter(|&n| n <= rest.len()).ok_or_else(|| plain("validation result: its trajectories are shorter than its runs say"))?;
            let (mine, after) = rest.split_at(n);
            rest = after;
            runs.push(crate::studies::ComputedRun { label: run.label, kind: run.kind, gains: run.gains, states: mine.to_vec() });
        }
        if !rest.is_empty() {
            return Err(plain("validation result: its trajectories are longer than its runs say"));
        }
        let v = plan.adopt(runs, &t.skipped).map_err(js_err)?;
        let obj = validation_summary(&v)?;
        self.validation = Some(v);
        Ok(obj)
    }
}
