//! The own-data module (feature `wasm-own`; `pkg/ddpp_own.js`), loaded by the page's own-data
//! worker (`www/ownworker.js`): a record is parsed once into a [`Dataset`] that stays in the
//! module (the page never sends the numbers back), identified with every estimator, validated
//! and bootstrapped ([`crate::identify::identify_with`], with a progress callback), and its charts
//! are returned as chart specifications ([`crate::figures::spec`]) for the lab module to draw on
//! the main thread: this module knows no canvas. It also writes the page's report
//! ([`report_html`], for `www/reportworker.js`), whose figures are SVG text. The page's lesson
//! player (`www/lessonplayer.js`) loads it on the main thread to check a lesson file ([`check_lesson`]).

use serde::Serialize;
use wasm_bindgen::prelude::*;

use super::{js_err, plain, to_js, to_json_text, value_from_js};

/// Runs the data-driven pole-placement method on a record in the CLI's JSON `identify` input
/// shape (`{x0, u0, poles, …}`); returns the CLI's output shape.
#[wasm_bindgen]
pub fn identify(input: JsValue) -> Result<JsValue, JsValue> {
    let i: crate::identify::IdentifyInput = crate::config::from_value_with_path(value_from_js(input, "input")?, "input").map_err(js_err)?;
    to_js(&crate::identify::identify(&i).map_err(js_err)?)
}

/// The handout of a setting as one self-contained HTML file, the same as `ddpp report` writes
/// ([`crate::figures::report::build`]): `request` is `{config, preset?, link?, montecarlo?:
/// {config, summary}, validation?: {tiltDeg, horizon, boundDeg}}`, read against an allow-list
/// ([`crate::figures::report::ReportRequest::from_value`]); errors name the field. Lives in this
/// module, not the lab's, which has no room for the report builder and the SVG drawing.
#[wasm_bindgen(js_name = reportHtml)]
pub fn report_html(request: JsValue) -> Result<String, JsValue> {
    let r = crate::figures::report::ReportRequest::from_value(value_from_js(request, "report")?).map_err(js_err)?;
    crate::figures::report::build(&r).map_err(js_err)
}

/// Checks a lesson file's text against the format and every step's setting against the link's
/// allow-list (see [`crate::lesson`]); returns the lesson, or throws an `Error` naming the step
/// and the field. In this module, which the page loads only when a lesson opens, not in the lab
/// module, whose size every page load pays.
#[wasm_bindgen(js_name = checkLesson)]
pub fn check_lesson(text: &str) -> Result<JsValue, JsValue> {
    to_js(&crate::lesson::check_lesson(text).map_err(js_err)?)
}

/// The longest file text [`parse_dataset`] accepts, in bytes ([`crate::dataset::MAX_BYTES`]): the
/// worker refuses a longer text before copying it into the module's memory.
#[wasm_bindgen(js_name = datasetMaxBytes)]
#[must_use]
pub fn dataset_max_bytes() -> f64 {
    crate::dataset::MAX_BYTES as f64
}

/// Parses a CSV text (or the CLI's JSON) named `name` into a [`Dataset`]; `delimiter` is
/// `comma`, `semicolon` or `tab` to override the detection (empty: detect). Errors name the
/// line and column.
#[wasm_bindgen(js_name = parseDataset)]
pub fn parse_dataset(text: &str, name: &str, delimiter: Option<String>) -> Result<Dataset, JsValue> {
    let delimiter = match delimiter.as_deref() {
        None | Some("") | Some("auto") => None,
        Some(d) => Some(crate::dataset::Delimiter::parse(d, "delimiter").map_err(js_err)?),
    };
    let loaded = crate::identify::load(text, name, crate::dataset::CsvOptions { delimiter }).map_err(js_err)?;
    Ok(Dataset { loaded, last: None })
}

/// A recorded data set and its last identification.
#[wasm_bindgen]
pub struct Dataset {
    loaded: crate::identify::Loaded,
    last: Option<crate::identify::IdentifyOutput>,
}

/// The result as the page keeps it: the CLI's `identify --json` shape without the long series
/// (the residuals, the predictions' samples and the bootstrap's pole clouds), which reach the
/// page as chart data ([`Dataset::charts`]) and the JSON export ([`Dataset::result_json`]).
fn light(out: &crate::identify::IdentifyOutput) -> crate::identify::IdentifyOutput {
    let mut light = out.clone();
    light.residuals.values = crate::experiment::Series::default();
    light.residuals.time = Vec::new();
    if let Some(v) = &mut light.validation {
        for p in &mut v.predictions {
            p.segments.clear();
        }
    }
    if let Some(b) = &mut light.bootstrap {
        for s in &mut b.estimators {
            s.poles.clear();
        }
    }
    light
}

#[wasm_bindgen]
impl Dataset {
    /// `{name, format, rows, columns: [{name, missing}], delimiter, decimalComma,
    /// commentSamplingPeriod, warnings, suggestion}`; `suggestion` is a request (see
    /// [`crate::identify::DatasetRequest`]) to fill the form from.
    pub fn summary(&self) -> Result<JsValue, JsValue> {
        #[derive(Serialize)]
        #[serde(rename_all = "camelCase")]
        struct Column {
            name: String,
            missing: usize,
        }
        #[derive(Serialize)]
        #[serde(rename_all = "camelCase")]
        struct Summary<'a> {
            name: &'a str,
            format: &'a str,
            rows: usize,
            columns: Vec<Column>,
            #[serde(skip_serializing_if = "Option::is_none")]
            delimiter: Option<&'static str>,
            decimal_comma: bool,
            #[serde(skip_serializing_if = "Option::is_none")]
            comment_sampling_period: Option<f64>,
            warnings: &'a [String],
            suggestion: &'a crate::identify::DatasetRequest,
        }
        let d = &self.loaded.dataset;
        to_js(&Summary {
            name: &d.name,
            format: self.loaded.format,
            rows: d.rows(),
            columns: d.columns.iter().enumerate().map(|(i, c)| Column { name: c.clone(), missing: d.missing(i) }).collect(),
            delimiter: d.delimiter.map(|x| x.name()),
            decimal_comma: d.decimal_comma,
            comment_sampling_period: d.comment_sampling_period,
            warnings: &d.warnings,
            suggestion: &self.loaded.suggestion,
        })
    }

    /// Runs every estimator for `request` (a [`crate::identify::DatasetRequest`]; unknown fields
    /// are refused), validates and bootstraps as it asks, and keeps the result for the charts and
    /// the export. `progress(stage, fraction)` is called as the work proceeds (stages
    /// `identify`, `validate`, `bootstrap`, `done`; an exception in it is ignored). Returns the
    /// result without its long series (see [`Dataset::charts`]). On an error the previous result
    /// is kept.
    pub fn identify(&mut self, request: JsValue, progress: Option<js_sys::Function>) -> Result<JsValue, JsValue> {
        self.run(request, None, progress)
    }

    /// [`Dataset::identify`] with a second record to validate on (`validation.kind = "file"`;
    /// the same columns).
    #[wasm_bindgen(js_name = identifyWith)]
    pub fn identify_with(&mut self, request: JsValue, validation: &Dataset, progress: Option<js_sys::Function>) -> Result<JsValue, JsValue> {
        self.run(request, Some(&validation.loaded.dataset), progress)
    }

    fn run(&mut self, request: JsValue, validation: Option<&crate::dataset::Dataset>, progress: Option<js_sys::Function>) -> Result<JsValue, JsValue> {
        let r: crate::identify::DatasetRequest = crate::config::from_value_with_path(value_from_js(request, "request")?, "request").map_err(js_err)?;
        let mut report = |stage: &str, fraction: f64| {
            if let Some(f) = &progress {
                let _ = f.call2(&JsValue::NULL, &JsValue::from_str(stage), &JsValue::from_f64(fraction));
            }
        };
        let out = crate::identify::identify_with(&self.loaded.dataset, &r, validation, &mut report).map_err(js_err)?;
        let obj = to_js(&light(&out))?;
        self.last = Some(out);
        Ok(obj)
    }

    fn last(&self) -> Result<&crate::identify::IdentifyOutput, JsValue> {
        self.last.as_ref().ok_or_else(|| plain("no result yet: identify first"))
    }

    /// The charts of the last result as chart specifications, for the lab module's `drawChart`
    /// and `chartSvg`: `{poleMap, residuals: [one per state], predictions: [one per state, or
    /// none without validation], closedLoops, clouds: [{label, points, marker, color}]}` (see
    /// [`crate::figures::from_identify::charts`]), a few thousand numbers each however long the
    /// record.
    pub fn charts(&self) -> Result<JsValue, JsValue> {
        to_js(&crate::figures::from_identify::charts(self.last()?))
    }

    /// The last result in the CLI's `identify --json` shape, every series included.
    #[wasm_bindgen(js_name = resultJson)]
    pub fn result_json(&self) -> Result<String, JsValue> {
        to_json_text(self.last()?)
    }

    /// Whether the last result is there (a worker asked to export checks it before re-running).
    #[wasm_bindgen(js_name = hasResult)]
    pub fn has_result(&self) -> bool {
        self.last.is_some()
    }
}
