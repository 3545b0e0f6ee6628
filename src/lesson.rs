//! Lessons: an ordered list of steps through the page, for a lecture (`docs/lessons.md` has the
//! format; the page serves the built-in lesson and an example as JSON files beside it).
//!
//! Each step has a setting in the URL-state form ([`crate::urlstate`]), the results tab and
//! panels to show, a caption, an optional highlight (a Table 2 cell, a desired pole, a curve),
//! an optional Monte Carlo, and claims: facts the caption states, in a small language that
//! [`evaluate`] checks against the numbers the step's setting computes.
//!
//! A lesson file comes from a teacher, so [`check_lesson`] reads it as hostile JSON: every
//! object against its own allow-list of keys, every setting through the link decoder, every
//! value typed and bounded; an error names the step and the field (`step 3:
//! setting.experiment.noiseScale …`).

use serde::Serialize;
use serde_json::{Map, Value};

use crate::error::{Error, Result};
use crate::urlstate::{decode_hash, EMBED_PANELS};

/// The value of a lesson's `format` field.
pub const FORMAT: &str = "ddpp-lesson/1";
/// Largest lesson file accepted, in bytes.
pub const MAX_BYTES: usize = 262_144;
/// Most steps in a lesson.
pub const MAX_STEPS: usize = 60;
/// Most claims in a step.
pub const MAX_CLAIMS: usize = 8;
/// Longest title, in characters.
pub const MAX_TITLE: usize = 120;
/// Longest caption, in characters.
pub const MAX_CAPTION: usize = 600;
/// Most seeds a step's Monte Carlo may ask for.
pub const MAX_SEEDS: u64 = 2000;
/// The results tabs a step may show.
pub const TABS: [&str; 5] = ["overview", "signals", "model", "studies", "plant"];
/// The metrics of Table 2 a claim or a highlight may name (per subsystem).
pub const METRICS: [&str; 5] = ["dlAd", "dA", "dB", "dlA", "dG"];
/// The curves a highlight may name, with how many there are of each (`noise`: θw, θb, φ).
pub const CURVES: [(&str, usize); 3] = [("noise", 3), ("excitation", 2), ("state", 6)];
/// What a claim's quantity may be `of`.
pub const QUANTITIES: [&str; 6] = [
    "metric",
    "paper",
    "spectralRadius",
    "rigSpectralRadius",
    "excitationRatio",
    "staysUp",
];
/// The order statistics of a Monte Carlo a quantity may take.
pub const STATS: [&str; 3] = ["p10", "median", "p90"];
/// Table 2's columns, for a `paper` quantity.
pub const COLUMNS: [&str; 6] = ["initial", "a", "b", "c", "d", "e"];
/// The tab each panel is on (`controls` is beside every tab).
pub const PANEL_TABS: [(&str, &str); 12] = [
    ("polemap", "overview"),
    ("metrics", "overview"),
    ("noise", "signals"),
    ("excitation", "signals"),
    ("response", "signals"),
    ("model", "model"),
    ("poles", "model"),
    ("diagnostics", "model"),
    ("montecarlo", "studies"),
    ("sweep", "studies"),
    ("plant", "plant"),
    ("animation", "plant"),
];
const METHOD_LABELS: [&str; 7] = ["LS", "TLS", "2-step", "BC-LS", "Mixed", "W-TLS", "IV"];

/// A lesson, checked.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Lesson {
    /// Always [`FORMAT`].
    pub format: String,
    /// Its title.
    pub title: String,
    /// The steps, in order.
    pub steps: Vec<Step>,
}

/// One step of a lesson.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Step {
    /// A short title.
    pub title: String,
    /// The setting, in the URL-state form (`preset=b&experiment.noiseScale=10`; empty: the
    /// defaults).
    pub setting: String,
    /// The results tab to show (one of [`TABS`]).
    pub tab: String,
    /// The panels to show (names of [`EMBED_PANELS`]; `controls` shows the controls); empty:
    /// every panel of the tab, without the controls.
    pub panels: Vec<String>,
    /// What to look at.
    pub caption: String,
    /// One element to point at.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub highlight: Option<Highlight>,
    /// A Monte Carlo of the setting the step runs (and its claims may use).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub montecarlo: Option<MonteCarloSpec>,
    /// The facts the caption states, checkable by [`evaluate`].
    pub claims: Vec<Claim>,
}

/// The element a step points at.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase", tag = "kind")]
pub enum Highlight {
    /// A cell of the Table 2 metrics: `metric` of subsystem `subsystem` for solve `solve`
    /// (`initial`, `paper` or a solve's label).
    Cell {
        /// One of [`METRICS`].
        metric: String,
        /// 1 or 2.
        subsystem: u8,
        /// The column.
        solve: String,
    },
    /// Desired pole `index` (0-based, in the field's order) of subsystem `subsystem`.
    Pole {
        /// 1 or 2.
        subsystem: u8,
        /// 0-based.
        index: usize,
    },
    /// Curve `index` of the signals panel `panel` (see [`CURVES`]).
    Curve {
        /// `noise`, `excitation` or `state`.
        panel: String,
        /// 0-based.
        index: usize,
    },
}

/// A Monte Carlo over seeds: `seeds` runs, varying the seed `vary`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct MonteCarloSpec {
    /// Number of seeds (1 … [`MAX_SEEDS`]).
    pub seeds: usize,
    /// Which seed varies.
    pub vary: crate::studies::Vary,
}

/// A number a step computes.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Quantity {
    /// One of [`QUANTITIES`]: a Table 2 `metric` of a solve, the `paper`'s printed value, the
    /// `spectralRadius` of the achieved closed loop (the rig's, `rigSpectralRadius`, in rig
    /// mode), the eq. (46) `excitationRatio`, or `staysUp` (1 when the solve's gain keeps the
    /// nonlinear robot up from a 5° tilt for 10 s, 0 when it falls).
    pub of: String,
    /// For `metric` and `paper`: one of [`METRICS`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub metric: Option<String>,
    /// 1 or 2 (all but `staysUp`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub subsystem: Option<u8>,
    /// The solve's label (`LS`, `TLS+PF`, `2-step`, …), `selected`, or `initial` (the nominal
    /// design and the initial gain).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solve: Option<String>,
    /// For `paper`: the column of Table 2 (one of [`COLUMNS`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub column: Option<String>,
    /// For `metric` and `spectralRadius`: an order statistic ([`STATS`]) over the step's Monte
    /// Carlo instead of the step's one run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stat: Option<String>,
}

/// The right side of a claim: a number or another quantity.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Operand {
    /// A number.
    Value(f64),
    /// A quantity.
    Quantity(Quantity),
}

/// How a claim compares its two sides.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Comparison {
    /// `left < times × right`.
    Less,
    /// `left > times × right`.
    Greater,
    /// `right / factor ≤ left ≤ factor × right`.
    Within,
}

/// A fact a caption states: `left is right` (scaled by `times`, or within `factor`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Claim {
    /// The quantity the claim is about.
    pub left: Quantity,
    /// The comparison.
    pub is: Comparison,
    /// What it is compared with.
    pub right: Operand,
    /// For `less` and `greater`: a factor on the right side (default 1).
    pub times: f64,
    /// For `within`: the largest ratio either way (above 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub factor: Option<f64>,
}

/// `field.key`, or `step 2: key` after a step's prefix.
fn join(field: &str, key: &str) -> String {
    if field.ends_with(':') {
        format!("{field} {key}")
    } else {
        format!("{field}.{key}")
    }
}

fn quote(s: &str) -> String {
    let t: String = s
        .chars()
        .take(60)
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    if s.chars().count() > 60 {
        format!("\"{t}…\"")
    } else {
        format!("\"{t}\"")
    }
}

fn describe(v: &Value) -> String {
    match v {
        Value::String(s) => quote(s),
        Value::Object(_) => "an object".into(),
        Value::Array(_) => "an array".into(),
        other => quote(&other.to_string()),
    }
}

/// The object at `field`, refusing keys outside `allowed` and missing `required` ones.
fn object<'a>(
    v: &'a Value,
    field: &str,
    allowed: &[&str],
    required: &[&str],
) -> Result<&'a Map<String, Value>> {
    let Value::Object(m) = v else {
        return Err(Error::invalid(
            field,
            format!("must be a JSON object (got {})", describe(v)),
        ));
    };
    if let Some(k) = m.keys().find(|k| !allowed.contains(&k.as_str())) {
        return Err(Error::invalid(
            field,
            format!(
                "has the unknown field {}; the fields are {}",
                quote(k),
                allowed.join(", ")
            ),
        ));
    }
    if let Some(k) = required.iter().find(|k| !m.contains_key(**k)) {
        return Err(Error::invalid(join(field, k), "is missing"));
    }
    Ok(m)
}

fn text(m: &Map<String, Value>, key: &str, field: &str, max: usize) -> Result<Option<String>> {
    let f = || join(field, key);
    match m.get(key) {
        None => Ok(None),
        Some(Value::String(s)) if s.chars().count() <= max => Ok(Some(s.clone())),
        Some(Value::String(s)) => Err(Error::invalid(
            f(),
            format!("is {} characters long; at most {max}", s.chars().count()),
        )),
        Some(v) => Err(Error::invalid(
            f(),
            format!("must be text (got {})", describe(v)),
        )),
    }
}

fn one_of(
    m: &Map<String, Value>,
    key: &str,
    field: &str,
    allowed: &[&str],
) -> Result<Option<String>> {
    let Some(s) = text(m, key, field, 64)? else {
        return Ok(None);
    };
    if allowed.contains(&s.as_str()) {
        Ok(Some(s))
    } else {
        Err(Error::invalid(
            join(field, key),
            format!("must be one of {} (got {})", allowed.join(", "), quote(&s)),
        ))
    }
}

fn whole(m: &Map<String, Value>, key: &str, field: &str, lo: u64, hi: u64) -> Result<Option<u64>> {
    match m.get(key) {
        None => Ok(None),
        Some(v) => match v.as_u64() {
            Some(n) if (lo..=hi).contains(&n) => Ok(Some(n)),
            _ => Err(Error::invalid(
                join(field, key),
                format!(
                    "must be a whole number from {lo} to {hi} (got {})",
                    describe(v)
                ),
            )),
        },
    }
}

fn subsystem(m: &Map<String, Value>, field: &str) -> Result<Option<u8>> {
    Ok(whole(m, "subsystem", field, 1, 2)?.map(|n| n as u8))
}

fn positive(m: &Map<String, Value>, key: &str, field: &str) -> Result<Option<f64>> {
    match m.get(key) {
        None => Ok(None),
        Some(v) => match v.as_f64() {
            Some(x) if x.is_finite() && x > 0.0 => Ok(Some(x)),
            _ => Err(Error::invalid(
                join(field, key),
                format!("must be a positive number (got {})", describe(v)),
            )),
        },
    }
}

fn is_solve_label(s: &str) -> bool {
    s == "initial"
        || s == "selected"
        || METHOD_LABELS
            .iter()
            .any(|m| s == *m || s.strip_suffix("+PF") == Some(*m))
}

fn solve(m: &Map<String, Value>, field: &str) -> Result<Option<String>> {
    let Some(s) = text(m, "solve", field, 64)? else {
        return Ok(None);
    };
    if is_solve_label(&s) {
        Ok(Some(s))
    } else {
        Err(Error::invalid(join(field, "solve"), format!("must be initial, selected or a solve's label (LS, TLS, TLS+PF, 2-step, …) (got {})", quote(&s))))
    }
}

fn highlight(v: &Value, field: &str) -> Result<Highlight> {
    let Value::Object(m) = v else {
        return Err(Error::invalid(
            field,
            format!("must be a JSON object (got {})", describe(v)),
        ));
    };
    let kind = one_of(m, "kind", field, &["cell", "pole", "curve"])?
        .ok_or_else(|| Error::invalid(join(field, "kind"), "is missing"))?;
    Ok(match kind.as_str() {
        "cell" => {
            let m = object(
                v,
                field,
                &["kind", "metric", "subsystem", "solve"],
                &["metric", "subsystem", "solve"],
            )?;
            let metric = one_of(m, "metric", field, &METRICS)?.unwrap_or_default();
            let sub = subsystem(m, field)?.unwrap_or(1);
            let col = text(m, "solve", field, 64)?.unwrap_or_default();
            if col != "paper" && !is_solve_label(&col) {
                return Err(Error::invalid(
                    join(field, "solve"),
                    format!(
                        "must be initial, paper or a solve's label (got {})",
                        quote(&col)
                    ),
                ));
            }
            Highlight::Cell {
                metric,
                subsystem: sub,
                solve: col,
            }
        }
        "pole" => {
            let m = object(
                v,
                field,
                &["kind", "subsystem", "index"],
                &["subsystem", "index"],
            )?;
            let sub = subsystem(m, field)?.unwrap_or(1);
            let index =
                whole(m, "index", field, 0, if sub == 1 { 3 } else { 1 })?.unwrap_or(0) as usize;
            Highlight::Pole {
                subsystem: sub,
                index,
            }
        }
        _ => {
            let m = object(v, field, &["kind", "panel", "index"], &["panel", "index"])?;
            let names: Vec<&str> = CURVES.iter().map(|c| c.0).collect();
            let panel = one_of(m, "panel", field, &names)?.unwrap_or_default();
            let count = CURVES.iter().find(|c| c.0 == panel).map_or(1, |c| c.1);
            let index = whole(m, "index", field, 0, count as u64 - 1)?.unwrap_or(0) as usize;
            Highlight::Curve { panel, index }
        }
    })
}

fn quantity(v: &Value, field: &str, has_mc: bool) -> Result<Quantity> {
    let m = object(
        v,
        field,
        &["of", "metric", "subsystem", "solve", "column", "stat"],
        &["of"],
    )?;
    let of = one_of(m, "of", field, &QUANTITIES)?.unwrap_or_default();
    let q = Quantity {
        metric: one_of(m, "metric", field, &METRICS)?,
        subsystem: subsystem(m, field)?,
        solve: solve(m, field)?,
        column: one_of(m, "column", field, &COLUMNS)?,
        stat: one_of(m, "stat", field, &STATS)?,
        of,
    };
    let (needs, allowed): (&[&str], &[&str]) = match q.of.as_str() {
        "metric" => (&["metric", "subsystem", "solve"], &["stat"]),
        "paper" => (&["metric", "subsystem", "column"], &[]),
        "spectralRadius" => (&["subsystem", "solve"], &["stat"]),
        "rigSpectralRadius" => (&["subsystem", "solve"], &[]),
        "excitationRatio" => (&["subsystem"], &[]),
        _ => (&["solve"], &[]),
    };
    let present = [
        ("metric", q.metric.is_some()),
        ("subsystem", q.subsystem.is_some()),
        ("solve", q.solve.is_some()),
        ("column", q.column.is_some()),
        ("stat", q.stat.is_some()),
    ];
    for (key, here) in present {
        if here && !needs.contains(&key) && !allowed.contains(&key) {
            return Err(Error::invalid(
                join(field, key),
                format!("does not apply to a quantity of {}", quote(&q.of)),
            ));
        }
        if !here && needs.contains(&key) {
            return Err(Error::invalid(
                join(field, key),
                format!(
                    "is missing (a quantity of {} needs {})",
                    quote(&q.of),
                    needs.join(", ")
                ),
            ));
        }
    }
    if q.stat.is_some() && !has_mc {
        return Err(Error::invalid(
            join(field, "stat"),
            "needs the step's montecarlo",
        ));
    }
    if q.stat.is_some() && q.solve.as_deref() == Some("initial") {
        return Err(Error::invalid(
            join(field, "stat"),
            "does not apply to the initial design, which no seed changes",
        ));
    }
    Ok(q)
}

fn claim(v: &Value, field: &str, has_mc: bool) -> Result<Claim> {
    let m = object(
        v,
        field,
        &["left", "is", "right", "times", "factor"],
        &["left", "is", "right"],
    )?;
    let left = quantity(
        m.get("left").unwrap_or(&Value::Null),
        &join(field, "left"),
        has_mc,
    )?;
    let is = match one_of(m, "is", field, &["less", "greater", "within"])?.as_deref() {
        Some("less") => Comparison::Less,
        Some("greater") => Comparison::Greater,
        _ => Comparison::Within,
    };
    let right = match m.get("right") {
        Some(Value::Number(n)) => match n.as_f64() {
            Some(x) if x.is_finite() => Operand::Value(x),
            _ => {
                return Err(Error::invalid(
                    join(field, "right"),
                    "must be a finite number or a quantity",
                ))
            }
        },
        Some(other) => Operand::Quantity(quantity(other, &join(field, "right"), has_mc)?),
        None => return Err(Error::invalid(join(field, "right"), "is missing")),
    };
    let times = positive(m, "times", field)?;
    let factor = positive(m, "factor", field)?;
    match is {
        Comparison::Within => {
            if times.is_some() {
                return Err(Error::invalid(
                    join(field, "times"),
                    "does not apply to within (use factor)",
                ));
            }
            match factor {
                Some(f) if f > 1.0 => {}
                _ => {
                    return Err(Error::invalid(
                        join(field, "factor"),
                        "must be given for within, and above 1",
                    ))
                }
            }
        }
        _ if factor.is_some() => {
            return Err(Error::invalid(
                join(field, "factor"),
                "applies to within only (use times)",
            ))
        }
        _ => {}
    }
    Ok(Claim {
        left,
        is,
        right,
        times: times.unwrap_or(1.0),
        factor,
    })
}

fn step(v: &Value, n: usize) -> Result<Step> {
    let prefix = format!("step {n}:");
    let keys = [
        "title",
        "setting",
        "tab",
        "panels",
        "caption",
        "highlight",
        "montecarlo",
        "claims",
    ];
    let m = object(v, &prefix, &keys, &["title", "setting", "tab", "caption"])?;
    let field = |k: &str| join(&prefix, k);
    let title = text(m, "title", &prefix, MAX_TITLE)?.unwrap_or_default();
    let setting =
        text(m, "setting", &prefix, crate::urlstate::MAX_HASH_LENGTH)?.unwrap_or_default();
    // The setting goes through the link decoder and the configuration's own checks; an error
    // names the setting's path.
    let named = |e: Error| match e {
        Error::Invalid { field: f, message } if f == "link" => Error::invalid(field("setting"), message),
        Error::Invalid { field: f, message } => Error::invalid(field(&format!("setting.{f}")), message.trim_start_matches("in the link ").to_string()),
        other => Error::invalid(field("setting"), other.to_string()),
    };
    decode_hash(&setting).and_then(|link| link.config.validate().map(|_| ())).map_err(named)?;
    let tab = one_of(m, "tab", &prefix, &TABS)?.unwrap_or_default();
    let mut panels: Vec<String> = Vec::new();
    match m.get("panels") {
        None => {}
        Some(Value::Array(a)) if a.len() <= EMBED_PANELS.len() => {
            for (i, p) in a.iter().enumerate() {
                match p.as_str() {
                    Some(s) if EMBED_PANELS.contains(&s) && !panels.iter().any(|q| q == s) => {
                        if let Some((_, on)) = PANEL_TABS.iter().find(|(p, t)| *p == s && *t != tab)
                        {
                            return Err(Error::invalid(
                                field(&format!("panels[{i}]")),
                                format!("is {}, which is on the {on} tab, not on {tab}", quote(s)),
                            ));
                        }
                        panels.push(s.to_string());
                    }
                    _ => {
                        return Err(Error::invalid(
                            field(&format!("panels[{i}]")),
                            format!(
                                "must be one of {}, once each (got {})",
                                EMBED_PANELS.join(", "),
                                describe(p)
                            ),
                        ))
                    }
                }
            }
        }
        Some(p) => {
            return Err(Error::invalid(
                field("panels"),
                format!("must be an array of panel names (got {})", describe(p)),
            ))
        }
    }
    let caption = text(m, "caption", &prefix, MAX_CAPTION)?.unwrap_or_default();
    if caption.trim().is_empty() {
        return Err(Error::invalid(field("caption"), "is empty"));
    }
    let highlight = m
        .get("highlight")
        .map(|h| highlight(h, &field("highlight")))
        .transpose()?;
    let montecarlo = match m.get("montecarlo") {
        None => None,
        Some(v) => {
            let f = field("montecarlo");
            let mm = object(v, &f, &["seeds", "vary"], &["seeds"])?;
            let seeds = whole(mm, "seeds", &f, 1, MAX_SEEDS)?.unwrap_or(1) as usize;
            let vary = match one_of(mm, "vary", &f, &["noise", "excitation", "both"])?.as_deref() {
                Some("excitation") => crate::studies::Vary::Excitation,
                Some("both") => crate::studies::Vary::Both,
                _ => crate::studies::Vary::Noise,
            };
            Some(MonteCarloSpec { seeds, vary })
        }
    };
    let claims = match m.get("claims") {
        None => Vec::new(),
        Some(Value::Array(a)) if a.len() <= MAX_CLAIMS => a
            .iter()
            .enumerate()
            .map(|(i, c)| claim(c, &field(&format!("claims[{i}]")), montecarlo.is_some()))
            .collect::<Result<_>>()?,
        Some(_) => {
            return Err(Error::invalid(
                field("claims"),
                format!("must be an array of at most {MAX_CLAIMS} claims"),
            ))
        }
    };
    Ok(Step {
        title,
        setting,
        tab,
        panels,
        caption,
        highlight,
        montecarlo,
        claims,
    })
}

/// Reads and checks a lesson file's text.
///
/// # Errors
/// [`Error::Invalid`] naming the step and the field (`step 3: setting.experiment.noiseScale`)
/// with the bad value: text that is not JSON or too large, an unknown field, a missing or
/// mistyped value, a setting the link decoder refuses, a claim that does not say what it
/// compares.
pub fn check_lesson(text_in: &str) -> Result<Lesson> {
    if text_in.len() > MAX_BYTES {
        return Err(Error::invalid(
            "lesson",
            format!("is {} bytes long; at most {MAX_BYTES}", text_in.len()),
        ));
    }
    let v: Value = serde_json::from_str(text_in)
        .map_err(|e| Error::invalid("lesson", format!("is not valid JSON ({e})")))?;
    let m = object(
        &v,
        "lesson",
        &["format", "title", "steps"],
        &["format", "title", "steps"],
    )?;
    match m.get("format").and_then(Value::as_str) {
        Some(FORMAT) => {}
        _ => {
            return Err(Error::invalid(
                "lesson.format",
                format!(
                    "must be \"{FORMAT}\" (got {})",
                    describe(m.get("format").unwrap_or(&Value::Null))
                ),
            ))
        }
    }
    let title = text(m, "title", "lesson", MAX_TITLE)?.unwrap_or_default();
    let steps = match m.get("steps") {
        Some(Value::Array(a)) if !a.is_empty() && a.len() <= MAX_STEPS => a
            .iter()
            .enumerate()
            .map(|(i, s)| step(s, i + 1))
            .collect::<Result<Vec<_>>>()?,
        _ => {
            return Err(Error::invalid(
                "lesson.steps",
                format!("must be an array of 1 to {MAX_STEPS} steps"),
            ))
        }
    };
    Ok(Lesson {
        format: FORMAT.to_string(),
        title,
        steps,
    })
}

pub use evaluation::{evaluate, ClaimCheck};

/// The claims' evaluation: runs each step's setting (natively; the page does not evaluate).
mod evaluation {
    use serde::Serialize;

    use super::{Claim, Comparison, Lesson, Operand, Quantity, METRICS};
    use crate::error::{Error, Result};
    use crate::experiment::{Lab, RunResult};
    use crate::metrics::Metrics;
    use crate::studies::{
        run_seeds, summarize, validate_gains, SolveSummary, ValidationResult, ValidationSettings,
        PAPER,
    };

    /// One claim, evaluated.
    #[derive(Debug, Clone, PartialEq, Serialize)]
    #[serde(rename_all = "camelCase")]
    pub struct ClaimCheck {
        /// Step number (from 1).
        pub step: usize,
        /// Claim index in the step (from 0).
        pub claim: usize,
        /// The claim in words with both numbers (`step 3: dlAd1 of LS (0.46) greater than 2 × dlAd1 of TLS (0.14)`).
        pub text: String,
        /// The left side's value.
        pub left: f64,
        /// The right side's value, before `times`.
        pub right: f64,
        /// Whether the claim holds.
        pub holds: bool,
    }

    struct StepNumbers {
        result: RunResult,
        config: crate::config::Config,
        mc: Option<Vec<SolveSummary>>,
        robot: Option<ValidationResult>,
    }

    fn metric_of(m: &Metrics, key: &str) -> f64 {
        match key {
            "dlAd" => m.pole_error,
            "dA" => m.a_error,
            "dB" => m.b_error,
            "dlA" => m.model_pole_error,
            _ => m.impulse_error,
        }
    }

    fn label<'a>(n: &'a StepNumbers, solve: &'a str) -> &'a str {
        if solve == "selected" {
            &n.result.selected
        } else {
            solve
        }
    }

    fn value(n: &mut StepNumbers, q: &Quantity) -> Result<f64> {
        let sub = usize::from(q.subsystem.unwrap_or(1)).saturating_sub(1);
        let metric = q.metric.as_deref().unwrap_or("dlAd");
        let solve = q.solve.as_deref().unwrap_or("selected");
        let missing = |what: &str| {
            Error::invalid(
                "claim",
                format!("names {what}, which this step's setting does not compute"),
            )
        };
        if let Some(stat) = &q.stat {
            let l = label(n, solve).to_string();
            let summary =
                n.mc.as_ref()
                    .and_then(|s| s.iter().find(|s| s.label == l))
                    .ok_or_else(|| missing(&format!("the solve {l}")))?;
            let k = if q.of == "metric" {
                METRICS.iter().position(|m| *m == metric).unwrap_or(0)
            } else {
                0
            };
            if q.of == "spectralRadius" {
                return Err(Error::invalid(
                    "claim",
                    "a spectral radius over seeds is not computed; use stat with a metric",
                ));
            }
            let qs = summary
                .subsystems
                .get(sub)
                .and_then(|s| s.metrics.get(k).cloned().flatten())
                .ok_or_else(|| missing("a metric every seed failed"))?;
            return Ok(match stat.as_str() {
                "p10" => qs.p10,
                "p90" => qs.p90,
                _ => qs.median,
            });
        }
        let s = n
            .result
            .subsystems
            .get(sub)
            .ok_or_else(|| missing("a subsystem"))?;
        let outcome = |l: &str| {
            s.solves
                .iter()
                .find(|r| r.label == l)
                .and_then(|r| r.outcome.as_ref())
        };
        match q.of.as_str() {
            "metric" if solve == "initial" => Ok(metric_of(&s.initial, metric)),
            "metric" => outcome(label(n, solve))
                .map(|o| metric_of(&o.metrics, metric))
                .ok_or_else(|| missing(&format!("the solve {solve}"))),
            "paper" => {
                let col = super::COLUMNS
                    .iter()
                    .position(|c| Some(*c) == q.column.as_deref())
                    .unwrap_or(0);
                let k = METRICS.iter().position(|m| *m == metric).unwrap_or(0);
                PAPER
                    .get(col)
                    .and_then(|c| c.get(sub * 5 + k))
                    .copied()
                    .ok_or_else(|| missing("a paper value"))
            }
            "spectralRadius" if solve == "initial" => Ok(s
                .initial_poles
                .iter()
                .map(|z| z[0].hypot(z[1]))
                .fold(0.0, f64::max)),
            "spectralRadius" => outcome(label(n, solve))
                .map(|o| o.spectral_radius)
                .ok_or_else(|| missing(&format!("the solve {solve}"))),
            "rigSpectralRadius" if solve == "initial" => s
                .initial_rig_spectral_radius
                .ok_or_else(|| missing("a rig (experiment.measurement.kind = rig)")),
            "rigSpectralRadius" => outcome(label(n, solve))
                .and_then(|o| o.rig_spectral_radius)
                .ok_or_else(|| missing("a rig's solve (experiment.measurement.kind = rig)")),
            "excitationRatio" => Ok(s.excitation_ratio),
            _ => {
                if n.robot.is_none() {
                    n.robot = Some(validate_gains(
                        &n.config,
                        &n.result,
                        &ValidationSettings::default(),
                    )?);
                }
                let l = if solve == "initial" {
                    "F0".to_string()
                } else {
                    label(n, solve).to_string()
                };
                let run = n
                    .robot
                    .as_ref()
                    .and_then(|r| r.runs.iter().find(|x| x.label == l))
                    .ok_or_else(|| missing(&format!("the robot run of {l}")))?;
                Ok(if run.verdict.stays_up { 1.0 } else { 0.0 })
            }
        }
    }

    fn describe(q: &Quantity) -> String {
        let sub = q.subsystem.map(|s| s.to_string()).unwrap_or_default();
        let stat = q.stat.as_ref().map(|s| format!("{s} ")).unwrap_or_default();
        match q.of.as_str() {
            "metric" => format!(
                "{stat}{}{sub} of {}",
                q.metric.as_deref().unwrap_or(""),
                q.solve.as_deref().unwrap_or("")
            ),
            "paper" => format!(
                "the paper's {}{sub} ({})",
                q.metric.as_deref().unwrap_or(""),
                q.column.as_deref().unwrap_or("")
            ),
            "excitationRatio" => format!("the eq. (46) ratio{sub}"),
            "staysUp" => format!("staysUp of {}", q.solve.as_deref().unwrap_or("")),
            other => format!("{stat}{other}{sub} of {}", q.solve.as_deref().unwrap_or("")),
        }
    }

    fn check(n: &mut StepNumbers, c: &Claim, step: usize, index: usize) -> Result<ClaimCheck> {
        let left = value(n, &c.left)?;
        let (right, right_text) = match &c.right {
            Operand::Value(x) => (*x, format!("{x}")),
            Operand::Quantity(q) => {
                let x = value(n, q)?;
                (x, format!("{} ({})", describe(q), crate::error::Sig(x, 4)))
            }
        };
        let (holds, how) = match c.is {
            Comparison::Less => (left < c.times * right, "less than"),
            Comparison::Greater => (left > c.times * right, "greater than"),
            Comparison::Within => {
                let f = c.factor.unwrap_or(1.0);
                (
                    left >= right.min(right / f).min(right * f)
                        && left <= right.max(right * f).max(right / f),
                    "within",
                )
            }
        };
        let scale = match (c.is, c.factor) {
            (Comparison::Within, Some(f)) => format!(" a factor {f} of"),
            _ if (c.times - 1.0).abs() > 0.0 => format!(" {} ×", c.times),
            _ => String::new(),
        };
        let text = format!(
            "step {step}: {} ({}) {how}{scale} {right_text}",
            describe(&c.left),
            crate::error::Sig(left, 4)
        );
        Ok(ClaimCheck {
            step,
            claim: index,
            text,
            left,
            right,
            holds: holds && left.is_finite() && right.is_finite(),
        })
    }

    /// Evaluates every claim of `lesson`: runs each step's setting once (and its Monte Carlo,
    /// and the robot validation, when a claim needs them) and compares.
    ///
    /// # Errors
    /// A setting that does not run, or a claim naming a number its step does not compute (a
    /// solve the setting has no outcome for, a rig quantity without the rig).
    pub fn evaluate(lesson: &Lesson) -> Result<Vec<ClaimCheck>> {
        let mut out = Vec::new();
        let mut lab = Lab::new();
        for (i, step) in lesson.steps.iter().enumerate() {
            if step.claims.is_empty() {
                continue;
            }
            let name = |e: Error| match e {
                Error::Invalid { field, message } => {
                    Error::invalid(format!("step {}: {field}", i + 1), message)
                }
                other => Error::invalid(format!("step {}:", i + 1), other.to_string()),
            };
            let config = crate::urlstate::decode_hash(&step.setting)
                .map_err(name)?
                .config;
            let result = lab.run(&config).map_err(name)?;
            let mc = match step.montecarlo {
                Some(spec) => Some(summarize(
                    &run_seeds(&config, spec.vary, 0..spec.seeds).map_err(name)?,
                )),
                None => None,
            };
            let mut numbers = StepNumbers {
                result,
                config,
                mc,
                robot: None,
            };
            for (k, c) in step.claims.iter().enumerate() {
                out.push(check(&mut numbers, c, i + 1, k).map_err(name)?);
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"{"format":"ddpp-lesson/1","title":"t","steps":[{"title":"a","setting":"preset=b","tab":"overview","caption":"LS."}]}"#;

    #[test]
    fn a_minimal_lesson_is_read() {
        let l = check_lesson(MINIMAL).unwrap();
        assert_eq!(l.steps.len(), 1);
        assert_eq!(l.steps[0].setting, "preset=b");
        assert!(l.steps[0].panels.is_empty() && l.steps[0].claims.is_empty());
    }

    #[test]
    fn errors_name_the_step_and_the_field() {
        let with = |step: &str| {
            format!(
                r#"{{"format":"ddpp-lesson/1","title":"t","steps":[{{"title":"a","setting":"","tab":"overview","caption":"c"}},{step}]}}"#
            )
        };
        for (step, want) in [
            (
                r#"{"title":"b","setting":"experiment.noiseScale=abc","tab":"overview","caption":"c"}"#,
                "step 2: setting.experiment.noiseScale is \"abc\"",
            ),
            (
                r#"{"title":"b","setting":"experiment.noiseScal=1","tab":"overview","caption":"c"}"#,
                "step 2: setting names an unknown setting",
            ),
            (
                r#"{"title":"b","setting":"","tab":"own","caption":"c"}"#,
                "step 2: tab must be one of",
            ),
            (
                r#"{"title":"b","setting":"","tab":"overview","caption":"c","__proto__":1}"#,
                "step 2: has the unknown field \"__proto__\"",
            ),
            (
                r#"{"title":"b","setting":"","tab":"overview","caption":"c","panels":["metrics","x"]}"#,
                "step 2: panels[1] must be one of",
            ),
            (
                r#"{"title":"b","setting":"","tab":"overview","caption":"c","panels":["noise"]}"#,
                "step 2: panels[0] is \"noise\", which is on the signals tab",
            ),
            (
                r#"{"title":"b","setting":"","tab":"overview","caption":"c","highlight":{"kind":"pole","subsystem":2,"index":2}}"#,
                "step 2: highlight.index must be a whole number from 0 to 1",
            ),
            (
                r#"{"title":"b","setting":"","tab":"overview","caption":"c","claims":[{"left":{"of":"metric","metric":"dlAd","subsystem":1,"solve":"LS","stat":"median"},"is":"less","right":1}]}"#,
                "step 2: claims[0].left.stat needs the step's montecarlo",
            ),
            (
                r#"{"title":"b","setting":"","tab":"overview","caption":"c","claims":[{"left":{"of":"excitationRatio"},"is":"less","right":1}]}"#,
                "step 2: claims[0].left.subsystem is missing",
            ),
            (
                r#"{"title":"b","setting":"","tab":"overview","caption":"c","claims":[{"left":{"of":"excitationRatio","subsystem":1},"is":"within","right":1}]}"#,
                "step 2: claims[0].factor must be given",
            ),
        ] {
            let e = check_lesson(&with(step)).unwrap_err().to_string();
            assert!(e.starts_with(want), "{step}\n→ {e}");
        }
        assert!(check_lesson("{")
            .unwrap_err()
            .to_string()
            .starts_with("lesson is not valid JSON"));
        assert!(check_lesson(&"x".repeat(MAX_BYTES + 1))
            .unwrap_err()
            .to_string()
            .contains("at most"));
        assert!(
            check_lesson(&MINIMAL.replace("ddpp-lesson/1", "ddpp-lesson/2"))
                .unwrap_err()
                .to_string()
                .starts_with("lesson.format")
        );
    }
}
