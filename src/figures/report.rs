//! The handout: one self-contained HTML file of a setting, for course notes and printing.
//!
//! [`build`] runs the setting and writes the file; the CLI's `ddpp report` and the page's
//! "Download report" both call it (the page through the own-data module), so for the same setting
//! they write the same sections and numbers. The file holds, each in a `<section>` with an id:
//!
//! | id | what |
//! |---|---|
//! | `setting` | the link that reproduces the setting (its URL-state hash) and the configuration |
//! | `table2` | the run's Table 2 metrics per solve, with the paper's column when the setting is a preset, and the printed Table 2 (`table2-paper`) |
//! | `figures` | Figs. 2–5 as inline SVG ([`super::compose::paper_figures`]) |
//! | `diagnostics` | singular values, conditioning, informativity and eq. (46) per solve, and the warnings |
//! | `montecarlo` | the Monte Carlo summary and its figure, when one was run for this setting |
//! | `validation` | every gain on the nonlinear robot and its figure, when it was run |
//!
//! Every number of a table is in a cell carrying its exact value (`data-value`, shortest
//! round-trip digits) beside the printed four significant digits, so that a test can read the
//! numbers back. Every text from the user (the configuration's values, the link) is
//! HTML-escaped. The file loads nothing: the style is inline, the figures are inline SVG, and
//! its Content-Security-Policy (`default-src 'none'`) forbids any fetch. A print stylesheet
//! starts each section on a new page and scales the figures to the page width (A4 or Letter).

use serde::Deserialize;

use crate::config::{presets, Config, ExcitationKind, TargetKind, COLUMNS};
use crate::error::{Error, Num, Result};
use crate::experiment::{RunResult, SubsystemResult};
use crate::metrics::Metrics;
use crate::studies::{MonteCarloResult, ValidationResult, ValidationSettings, METRICS, PAPER};

/// Longest link accepted (characters), as the page's URL state ([`crate::urlstate::MAX_HASH_LENGTH`]).
pub const MAX_LINK: usize = 8192;
/// Most solves a Monte Carlo summary may list.
const MAX_SOLVES: usize = 32;
/// Most characters of a solve label or a note in a Monte Carlo summary.
const MAX_LABEL: usize = 400;
/// Most notes of a Monte Carlo summary.
const MAX_NOTES: usize = 200;

/// What a report is made of, as the page sends it (JSON, camelCase):
/// `{config, preset?, link?, montecarlo?: {config, summary}, validation?: {tiltDeg, horizon, boundDeg}}`.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportRequest {
    /// The setting.
    pub config: Config,
    /// The Table 2 preset the setting was chosen as (`initial`, `a` … `e`), when it still equals it.
    pub preset: Option<String>,
    /// The address of the page the setting came from; only its part before `#` is used, and only
    /// when it is an `http(s)` address (see [`page_address`]).
    pub link: Option<String>,
    /// A Monte Carlo summary of this setting (the CLI's `montecarlo --json` shape).
    pub montecarlo: Option<MonteCarloResult>,
    /// Validate every gain on the nonlinear robot with these settings.
    pub validation: Option<ValidationSettings>,
}

/// A Monte Carlo summary as the page sends it: the configuration it was run for and the summary.
#[derive(Debug, Clone, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct MonteCarloInput {
    config: serde_json::Value,
    summary: MonteCarloResult,
}

impl ReportRequest {
    /// A request for `config` alone.
    pub fn new(config: Config) -> Self {
        ReportRequest { config, preset: None, link: None, montecarlo: None, validation: None }
    }

    /// Reads the page's JSON request against an allow-list of fields; errors name the field
    /// (`config.solver.prefilter.order`, `montecarlo.summary.seeds`, `link`).
    ///
    /// # Errors
    /// [`Error::Invalid`] naming the first bad field.
    pub fn from_value(value: serde_json::Value) -> Result<ReportRequest> {
        let serde_json::Value::Object(mut map) = value else {
            return Err(Error::invalid("report", "must be an object {config, preset, link, montecarlo, validation}"));
        };
        if let Some(key) = map.keys().find(|k| !["config", "preset", "link", "montecarlo", "validation"].contains(&k.as_str())) {
            return Err(Error::invalid("report", format!("has an unknown field {}", quoted(key))));
        }
        let config = Config::from_value(map.remove("config").ok_or_else(|| Error::invalid("config", "is missing"))?)?;
        let text = |v: Option<serde_json::Value>, field: &str| -> Result<Option<String>> {
            match v {
                None | Some(serde_json::Value::Null) => Ok(None),
                Some(serde_json::Value::String(s)) => Ok(Some(s)),
                Some(_) => Err(Error::invalid(field, "must be a text")),
            }
        };
        let preset = text(map.remove("preset"), "preset")?;
        let link = text(map.remove("link"), "link")?;
        let montecarlo = match map.remove("montecarlo") {
            None | Some(serde_json::Value::Null) => None,
            Some(v) => {
                let input: MonteCarloInput = crate::config::from_value_with_path(v, "montecarlo")?;
                let study = Config::from_value(input.config).map_err(|e| prefixed(e, "montecarlo."))?;
                if study != config {
                    return Err(Error::invalid("montecarlo.config", "is not the setting of the report: run the Monte Carlo again for this setting"));
                }
                Some(input.summary)
            }
        };
        let validation = match map.remove("validation") {
            None | Some(serde_json::Value::Null) => None,
            Some(v) => Some(crate::config::from_value_with_path::<ValidationSettings>(v, "validation")?),
        };
        Ok(ReportRequest { config, preset, link, montecarlo, validation })
    }
}

fn prefixed(e: Error, prefix: &str) -> Error {
    match e {
        Error::Invalid { field, message } => Error::Invalid { field: format!("{prefix}{field}"), message },
        other => other,
    }
}

fn quoted(s: &str) -> String {
    format!("\"{}\"", s.chars().take(40).collect::<String>())
}

/// Runs the request's setting (and its validation, if asked) and writes the report.
///
/// # Errors
/// [`Error::Invalid`] naming the bad field of the configuration, the preset, the link, the
/// Monte Carlo summary or the validation settings; an internal error if a figure fails to draw.
pub fn build(request: &ReportRequest) -> Result<String> {
    let config = &request.config;
    config.validate()?;
    let preset = preset_of(config, request.preset.as_deref())?;
    let address = match &request.link {
        Some(link) => page_address(link)?,
        None => None,
    };
    if let Some(mc) = &request.montecarlo {
        check_montecarlo(mc)?;
    }
    let run = crate::experiment::run(config)?;
    let validation = match &request.validation {
        Some(s) => {
            s.validate()?;
            Some(crate::studies::validate_gains(config, &run, s)?)
        }
        None => None,
    };
    html(&Report { config, preset: preset.as_deref(), address: address.as_deref(), run: &run, montecarlo: request.montecarlo.as_ref(), validation: validation.as_ref() })
}

/// The preset of `config`: `asked` if it is one and the configuration equals it, otherwise the
/// last preset the configuration equals ((d) rather than (initial), as the page does), if any.
///
/// # Errors
/// [`Error::Invalid`] naming `preset` when `asked` is not a preset.
fn preset_of(config: &Config, asked: Option<&str>) -> Result<Option<String>> {
    let all = presets();
    if let Some(id) = asked {
        let p = all.iter().find(|p| p.id == id).ok_or_else(|| Error::invalid("preset", format!("must be one of {} (got {})", COLUMNS.join(", "), quoted(id))))?;
        if p.config == *config {
            return Ok(Some(p.id.clone()));
        }
    }
    Ok(all.iter().rev().find(|p| p.config == *config).map(|p| p.id.clone()))
}

/// The address of the page in `link` (the part before `#`), when it is an `http://` or
/// `https://` address of printable ASCII without quotes, angle brackets, backslashes or spaces;
/// `None` for a bare hash (`#preset=d` or `preset=d`). The report links to this address with the
/// hash of its own setting, so the link always reproduces what the report shows.
///
/// # Errors
/// [`Error::Invalid`] naming `link` for anything else (another scheme, such as `javascript:`
/// or `data:`, or characters that do not belong in an address).
pub fn page_address(link: &str) -> Result<Option<String>> {
    if link.chars().count() > MAX_LINK {
        return Err(Error::invalid("link", format!("is longer than {MAX_LINK} characters")));
    }
    let base = link.split_once('#').map_or(link, |(b, _)| b).trim();
    if base.is_empty() || !link.contains('#') && !base.contains("://") {
        return Ok(None);
    }
    let lower = base.to_ascii_lowercase();
    let rest = lower.strip_prefix("https://").or_else(|| lower.strip_prefix("http://"));
    let bad_char = base.chars().find(|c| !c.is_ascii_graphic() || matches!(c, '"' | '\'' | '<' | '>' | '\\' | '`'));
    match (rest, bad_char) {
        (Some(rest), None) if !rest.is_empty() && !rest.starts_with('/') => Ok(Some(base.to_string())),
        (_, Some(c)) => Err(Error::invalid("link", format!("must be the page's address with its #hash (it holds the character {})", quoted(&c.to_string())))),
        _ => Err(Error::invalid("link", format!("must be the page's http:// or https:// address with its #hash (got {})", quoted(base)))),
    }
}

/// Bounds a Monte Carlo summary from outside, so that no summary makes the report large or its
/// drawing fail.
fn check_montecarlo(mc: &MonteCarloResult) -> Result<()> {
    let bad = |field: String, message: String| Err(Error::invalid(field, message));
    if !(1..=crate::studies::MAX_SEEDS).contains(&mc.seeds) {
        return bad("montecarlo.summary.seeds".into(), format!("must be from 1 to {} (got {})", crate::studies::MAX_SEEDS, mc.seeds));
    }
    if mc.solves.is_empty() || mc.solves.len() > MAX_SOLVES {
        return bad("montecarlo.summary.solves".into(), format!("must list 1 to {MAX_SOLVES} solves (got {})", mc.solves.len()));
    }
    if mc.desired_poles.len() != 2 || mc.desired_poles.iter().any(|p| p.len() > crate::solver::MAX_STATES) {
        return bad("montecarlo.summary.desiredPoles".into(), "must hold the poles of the two subsystems".into());
    }
    for (i, s) in mc.solves.iter().enumerate() {
        if s.label.chars().count() > MAX_LABEL {
            return bad(format!("montecarlo.summary.solves[{i}].label"), format!("is longer than {MAX_LABEL} characters"));
        }
        if s.subsystems.len() != 2 {
            return bad(format!("montecarlo.summary.solves[{i}].subsystems"), format!("must hold 2 subsystems (got {})", s.subsystems.len()));
        }
        for (j, sub) in s.subsystems.iter().enumerate() {
            if sub.metrics.len() != 5 {
                return bad(format!("montecarlo.summary.solves[{i}].subsystems[{j}].metrics"), format!("must hold 5 metrics (got {})", sub.metrics.len()));
            }
            if sub.cloud.len() > crate::studies::CLOUD_SEEDS * crate::solver::MAX_STATES {
                return bad(format!("montecarlo.summary.solves[{i}].subsystems[{j}].cloud"), "holds too many poles".into());
            }
        }
    }
    let texts = mc.paper_notes.iter().map(|n| n.text.as_str()).chain(mc.stability_notes.iter().map(String::as_str)).chain(mc.failed_runs.iter().map(|(_, t)| t.as_str()));
    if mc.paper_notes.len() + mc.stability_notes.len() > MAX_NOTES || mc.failed_runs.len() > mc.seeds {
        return bad("montecarlo.summary".into(), "holds more notes than its seeds give".into());
    }
    for t in texts {
        if t.chars().count() > MAX_LABEL {
            return bad("montecarlo.summary".into(), format!("holds a note longer than {MAX_LABEL} characters"));
        }
    }
    Ok(())
}

/// Everything a report shows, computed.
pub struct Report<'a> {
    /// The setting.
    pub config: &'a Config,
    /// Its Table 2 preset, if it is one.
    pub preset: Option<&'a str>,
    /// The page's address the link starts with (already checked by [`page_address`]).
    pub address: Option<&'a str>,
    /// The run of the setting.
    pub run: &'a RunResult,
    /// A Monte Carlo summary of the setting.
    pub montecarlo: Option<&'a MonteCarloResult>,
    /// The validation of the run's gains.
    pub validation: Option<&'a ValidationResult>,
}

/// HTML-escapes a text for element content and double-quoted attributes.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Four significant digits, as Table 2 prints (`0.04662`, `29.32`, `1.234e-5`).
fn sig4(x: f64) -> String {
    if x.is_nan() {
        return "–".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "∞".into() } else { "−∞".into() };
    }
    let a = x.abs();
    if a == 0.0 {
        return "0".into();
    }
    if !(1e-3..1e4).contains(&a) {
        return format!("{x:.3e}");
    }
    let digits = (4 - (a.log10().floor() as i32 + 1)).max(0) as usize;
    format!("{x:.digits$}")
}

/// The exact value of a cell: shortest round-trip digits, `NaN` and `Infinity` as JavaScript's
/// `Number()` reads them.
fn exact(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 { "Infinity".into() } else { "-Infinity".into() }
    } else {
        Num(x).to_string()
    }
}

/// A numeric cell `<td class="num" data-value="…" …>printed</td>`; `attrs` are already escaped.
fn num_cell(x: f64, attrs: &str) -> String {
    format!("<td class=\"num\" data-value=\"{}\"{attrs}>{}</td>", exact(x), sig4(x))
}

/// `median [p10, p90]` of a quantile summary as one cell with its three values.
fn quantile_cell(q: Option<&crate::stats::Quantiles>, attrs: &str) -> String {
    match q {
        Some(q) => format!(
            "<td class=\"num q\" data-value=\"{}\" data-p10=\"{}\" data-p90=\"{}\"{attrs}>{} <span class=\"band\">[{}, {}]</span></td>",
            exact(q.median),
            exact(q.p10),
            exact(q.p90),
            sig4(q.median),
            sig4(q.p10),
            sig4(q.p90)
        ),
        None => format!("<td class=\"na\"{attrs}>–</td>"),
    }
}

/// The on-screen names of the Table 2 metrics, by index within a subsystem.
const METRIC_NAMES: [&str; 5] = ["δλ(Ad)", "ΔA", "ΔB", "δλ(A)", "ΔG"];

fn metric_of(m: &Metrics, k: usize) -> f64 {
    match k {
        0 => m.pole_error,
        1 => m.a_error,
        2 => m.b_error,
        3 => m.model_pole_error,
        _ => m.impulse_error,
    }
}

/// Solve labels in the order the run lists them (union over the subsystems).
fn solve_labels(run: &RunResult) -> Vec<&str> {
    let mut labels: Vec<&str> = Vec::new();
    for s in &run.subsystems {
        for v in &s.solves {
            if !labels.contains(&v.label.as_str()) {
                labels.push(&v.label);
            }
        }
    }
    labels
}

const STYLE: &str = "\
:root{color-scheme:light}
body{font:14px/1.45 system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;color:#1a1a1a;background:#fff;margin:0 auto;max-width:980px;padding:16px 20px}
h1{font-size:22px;margin:0 0 4px}h2{font-size:18px;margin:24px 0 8px;border-bottom:1px solid #ccc;padding-bottom:2px}h3{font-size:15px;margin:16px 0 6px}
p.lede{color:#444;margin:0 0 12px}
table{border-collapse:collapse;margin:6px 0 12px;font-size:12.5px}
th,td{border:1px solid #bbb;padding:3px 6px;text-align:left;vertical-align:top}
th{background:#f2f2f2;font-weight:600}
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
td.q,td.rho{white-space:normal}.band,.nowrap{white-space:nowrap}
td.paper,th.paper{background:#fff6dc}
td.na{color:#777;text-align:center}
tr.group th{background:#e4ebf5}
.selected{outline:2px solid #2a6fdb;outline-offset:-2px}
.unstable{color:#b00020;font-weight:600}
code,pre{font:12px/1.4 ui-monospace,SFMono-Regular,Menlo,Consolas,monospace}
pre{background:#f6f6f6;border:1px solid #ddd;padding:8px;white-space:pre-wrap;word-break:break-all}
.link{word-break:break-all}
figure{margin:8px 0 16px}figure svg{display:block;max-width:100%;height:auto}
figcaption{font-size:12px;color:#444}
ul.notes li{margin:2px 0}
footer{margin-top:24px;font-size:12px;color:#555;border-top:1px solid #ccc;padding-top:6px}
@page{margin:12mm}
@media print{
body{max-width:none;padding:0;font-size:10.5pt}
section{break-before:page}
section:first-of-type{break-before:auto}
table{font-size:7.5pt}
th,td{padding:1px 2px}
.band{display:block;white-space:normal}
figure{break-inside:avoid}
tr{break-inside:avoid}
pre{font-size:8pt}
}
";

/// The report's HTML (see the module documentation for its sections).
///
/// # Errors
/// An internal error if a figure fails to draw.
pub fn html(r: &Report<'_>) -> Result<String> {
    let mut out = String::with_capacity(600_000);
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    out.push_str("<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'\">\n");
    out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    out.push_str(&format!("<meta name=\"generator\" content=\"ddpp {}\">\n", escape(crate::VERSION)));
    let title = match r.preset {
        Some(id) => format!("ddpp report: Table 2 column ({id})"),
        None => "ddpp report: a custom setting".to_string(),
    };
    out.push_str(&format!("<title>{}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n", escape(&title)));
    out.push_str(&format!(
        "<header><h1>{}</h1><p class=\"lede\">Data-driven pole placement after Shwe &amp; Yamamoto (2017), “An Improvement on Data-Driven Pole Placement for State Feedback Control and Model Identification”, Intelligent Control and Automation 8, 139–153: the simulated two-wheeled robot, the gains and models identified from its closed-loop record, and the metrics of the paper’s Table 2. Made by ddpp {}.</p></header>\n",
        escape(&title),
        escape(crate::VERSION)
    ));
    setting_section(&mut out, r)?;
    table2_section(&mut out, r);
    figures_section(&mut out, r)?;
    diagnostics_section(&mut out, r);
    if let Some(mc) = r.montecarlo {
        montecarlo_section(&mut out, r, mc)?;
    }
    if let Some(v) = r.validation {
        validation_section(&mut out, r, v)?;
    }
    out.push_str(&format!(
        "<footer>Reproduce this report with <code>ddpp report --link '#{}'{}{} --out report.html</code>, or open the link above in the page and press “Download report”. The file is self-contained: it loads nothing.</footer>\n</body>\n</html>\n",
        escape(&crate::urlstate::encode_hash(r.config, r.preset)?),
        r.montecarlo.map(|mc| format!(" --montecarlo {} --vary {}", mc.seeds, vary_name(mc.vary))).unwrap_or_default(),
        r.validation
            .map(|v| format!(" --validate --tilt {} --horizon {} --bound {}", Num(v.settings.tilt_deg), Num(v.settings.horizon), Num(v.settings.bound_deg)))
            .unwrap_or_default()
    ));
    Ok(out)
}

fn vary_name(v: crate::studies::Vary) -> &'static str {
    match v {
        crate::studies::Vary::Noise => "noise",
        crate::studies::Vary::Excitation => "excitation",
        crate::studies::Vary::Both => "both",
    }
}

/// Section `setting`: the link, the main settings in words and the whole configuration.
fn setting_section(out: &mut String, r: &Report<'_>) -> Result<()> {
    let c = r.config;
    let hash = crate::urlstate::encode_hash(c, r.preset)?;
    out.push_str("<section id=\"setting\">\n<h2>The setting</h2>\n");
    match r.address {
        Some(base) => {
            let href = format!("{base}#{hash}");
            out.push_str(&format!("<p>The link that reproduces it: <a class=\"link\" id=\"setting-link\" href=\"{0}\">{0}</a></p>\n", escape(&href)));
        }
        None => out.push_str(&format!(
            "<p>The link that reproduces it: the page’s address followed by <code class=\"link\" id=\"setting-link\">#{}</code>{}</p>\n",
            escape(&hash),
            if hash.is_empty() { " (nothing after the #: the defaults, Table 2 column (d))" } else { "" }
        )),
    }
    let preset = match r.preset {
        Some(id) => presets().into_iter().find(|p| p.id == id).map(|p| format!("({}) {}: {}", p.id, p.label, p.description)).unwrap_or_default(),
        None => "none (a custom setting)".into(),
    };
    let method = c.solver.method.name();
    let prefilter = if c.solver.prefilter.enabled { format!("on, order M = {}", c.solver.prefilter.order) } else { format!("off (order M = {} when on)", c.solver.prefilter.order) };
    let excitation = match c.experiment.excitation.kind {
        ExcitationKind::Chirp => "chirp",
        ExcitationKind::Random => "random",
    };
    let target = match c.target.kind {
        TargetKind::Canonical => "controllable canonical form of the desired poles",
        TargetKind::Nominal => "the nominal design",
        TargetKind::Explicit => "explicit (Ad, Bd)",
    };
    let noise: Vec<String> = c.experiment.noise_std.iter().map(|s| Num(*s).to_string()).collect();
    let poles = |p: &[[f64; 2]]| p.iter().map(|z| if z[1] == 0.0 { sig4(z[0]) } else { format!("{}{}{}i", sig4(z[0]), if z[1] < 0.0 { "−" } else { "+" }, sig4(z[1].abs())) }).collect::<Vec<_>>().join(", ");
    let rows: Vec<(&str, String)> = vec![
        ("Table 2 preset", preset),
        ("selected solve", format!("{} ({method})", r.run.selected)),
        ("prefilter", prefilter),
        ("excitation", excitation.to_string()),
        ("window", format!("start {}, length N = {}", c.experiment.window.start, c.experiment.window.length)),
        ("sampling period h", format!("{} s", Num(c.sampling_period))),
        ("noise σ per state", noise.join(", ")),
        ("noise factor (on every σ)", Num(c.experiment.noise_scale).to_string()),
        ("seeds", format!("excitation {}, noise {}", c.experiment.seeds.excitation, c.experiment.seeds.noise)),
        ("target (Ad, Bd)", target.to_string()),
        ("desired poles, subsystem 1", r.run.subsystems.first().map(|s| poles(&s.desired_poles)).unwrap_or_default()),
        ("desired poles, subsystem 2", r.run.subsystems.get(1).map(|s| poles(&s.desired_poles)).unwrap_or_default()),
    ];
    out.push_str("<table id=\"setting-table\"><tbody>\n");
    for (k, v) in rows {
        out.push_str(&format!("<tr><th scope=\"row\">{}</th><td>{}</td></tr>\n", escape(k), escape(&v)));
    }
    out.push_str("</tbody></table>\n<h3>The whole configuration (JSON, as <code>ddpp defaults</code> prints it)</h3>\n");
    let json = serde_json::to_string_pretty(c).map_err(|e| Error::Internal(e.to_string()))?;
    out.push_str(&format!("<pre id=\"setting-config\">{}</pre>\n</section>\n", escape(&json)));
    Ok(())
}

/// The paper's column for the preset, if any: `PAPER[column]`.
fn paper_column(preset: Option<&str>) -> Option<(usize, &'static str)> {
    let id = preset?;
    let c = COLUMNS.iter().position(|x| *x == id)?;
    Some((c, COLUMNS[c]))
}

/// Section `table2`: the run's metrics and the printed table.
fn table2_section(out: &mut String, r: &Report<'_>) {
    let run = r.run;
    let labels = solve_labels(run);
    let paper = paper_column(r.preset);
    out.push_str("<section id=\"table2\">\n<h2>Table 2: the metrics of this run</h2>\n");
    out.push_str("<p>Per subsystem: δλ(Ad) = max |λ(A + BF) − p| (eq. (65)), ΔA = ‖A − Â‖, ΔB = ‖B − B̂‖ (eq. (66)), δλ(A) = max |λ(A) − λ(Â)| (eq. (67)) and ΔG, the impulse-response error (eq. (68) with the convention that reproduces the printed table). “(initial)” is the nominal model and the initial gain. One run is one draw of the noise: the Monte Carlo shows the spread over seeds.</p>\n");
    let cols = labels.len() + 2 + usize::from(paper.is_some());
    out.push_str("<table id=\"table2-run\">\n<thead><tr><th scope=\"col\">metric</th><th scope=\"col\" data-col=\"initial\">(initial)</th>");
    for l in &labels {
        let order = run.subsystems.first().and_then(|s| s.solves.iter().find(|v| v.label == *l)).map_or(1, |v| v.prefilter_order);
        let head = if order > 1 { format!("{l} (M = {order})") } else { (*l).to_string() };
        let selected = if *l == run.selected { " class=\"selected\"" } else { "" };
        out.push_str(&format!("<th scope=\"col\" data-col=\"{}\"{selected}>{}{}</th>", escape(l), escape(&head), if *l == run.selected { " (selected)" } else { "" }));
    }
    if let Some((_, id)) = paper {
        out.push_str(&format!("<th scope=\"col\" class=\"paper\" data-col=\"paper\">paper ({})</th>", escape(id)));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for (s, sub) in run.subsystems.iter().enumerate().take(2) {
        out.push_str(&format!("<tr class=\"group\"><th colspan=\"{cols}\" scope=\"colgroup\">subsystem {} ({})</th></tr>\n", s + 1, if s == 0 { "θw, θb, θ̇w, θ̇b" } else { "φ, φ̇" }));
        for (k, name) in METRIC_NAMES.iter().enumerate() {
            let key = METRICS[s * 5 + k];
            out.push_str(&format!("<tr><th scope=\"row\">{name}{}</th>", s + 1));
            out.push_str(&num_cell(metric_of(&sub.initial, k), &format!(" data-col=\"initial\" data-metric=\"{key}\"")));
            for l in &labels {
                out.push_str(&solve_metric_cell(sub, l, k, key));
            }
            if let Some((c, _)) = paper {
                let v = PAPER.get(c).and_then(|col| col.get(s * 5 + k)).copied().unwrap_or(f64::NAN);
                out.push_str(&format!("<td class=\"num paper\" data-value=\"{}\" data-col=\"paper\" data-metric=\"{key}\">{}</td>", exact(v), paper_text(v)));
            }
            out.push_str("</tr>\n");
        }
        out.push_str(&format!("<tr><th scope=\"row\">closed loop {}: ρ = max |eig(A + BF)|</th>", s + 1));
        let r0 = sub.initial_poles.iter().fold(0.0_f64, |m, z| m.max(z[0].hypot(z[1])));
        out.push_str(&radius_cell(r0, "initial", s));
        for l in &labels {
            match sub.solves.iter().find(|v| v.label == *l).and_then(|v| v.outcome.as_ref()) {
                Some(o) => out.push_str(&radius_cell(o.rig_spectral_radius.map_or(o.spectral_radius, |rr| rr.max(o.spectral_radius)), l, s)),
                None => out.push_str("<td class=\"na\">–</td>"),
            }
        }
        if paper.is_some() {
            out.push_str("<td class=\"na paper\">–</td>");
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n");
    let failed: Vec<String> = run
        .subsystems
        .iter()
        .enumerate()
        .flat_map(|(s, sub)| sub.solves.iter().filter_map(move |v| v.error.as_ref().map(|e| format!("{} of subsystem {}: {e}", v.label, s + 1))))
        .collect();
    if !failed.is_empty() {
        out.push_str("<ul class=\"notes\" id=\"table2-failed\">");
        for f in failed {
            out.push_str(&format!("<li>failed: {}</li>", escape(&f)));
        }
        out.push_str("</ul>\n");
    }
    out.push_str("<h3>Table 2 as the paper prints it (one run each)</h3>\n<table id=\"table2-paper\">\n<thead><tr><th scope=\"col\">metric</th>");
    for (c, id) in COLUMNS.iter().enumerate() {
        let head = if c == 0 { "(initial)".to_string() } else { format!("({id})") };
        out.push_str(&format!("<th scope=\"col\" data-col=\"{id}\">{head}</th>"));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for (m, key) in METRICS.iter().enumerate() {
        out.push_str(&format!("<tr><th scope=\"row\">{}{}</th>", METRIC_NAMES[m % 5], m / 5 + 1));
        for (c, id) in COLUMNS.iter().enumerate() {
            let v = PAPER[c][m];
            out.push_str(&format!("<td class=\"num paper\" data-value=\"{}\" data-col=\"{id}\" data-metric=\"{key}\">{}</td>", exact(v), paper_text(v)));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n<p>Columns: (a) LS, noiseless data, random excitation; (b) LS, noisy; (c) TLS, noisy; (d) TLS with the prefilter (M = 6), noisy; (e) TLS with the prefilter, noisy, chirp excitation.</p>\n</section>\n");
}

/// A value as Table 2 prints it (0 as 0.0000).
fn paper_text(x: f64) -> String {
    if x == 0.0 {
        "0.0000".into()
    } else {
        Num(x).to_string()
    }
}

fn solve_metric_cell(sub: &SubsystemResult, label: &str, k: usize, key: &str) -> String {
    let attrs = format!(" data-col=\"{}\" data-metric=\"{key}\"", escape(label));
    match sub.solves.iter().find(|v| v.label == label) {
        Some(v) => match &v.outcome {
            Some(o) => num_cell(metric_of(&o.metrics, k), &attrs),
            None => format!("<td class=\"na\"{attrs}>failed</td>"),
        },
        None => format!("<td class=\"na\"{attrs}>–</td>"),
    }
}

fn radius_cell(radius: f64, label: &str, sub: usize) -> String {
    let stable = radius < 1.0;
    format!(
        "<td class=\"num rho{}\" data-value=\"{}\" data-col=\"{}\" data-metric=\"rho{}\">{}, <span class=\"nowrap\">ρ = {}</span></td>",
        if stable { "" } else { " unstable" },
        exact(radius),
        escape(label),
        sub + 1,
        if stable { "stable" } else { "unstable" },
        sig4(radius)
    )
}

/// An SVG document as an inline `<svg>` element: without its XML declaration and without the
/// namespace attributes, which HTML does not need (and which would be the file's only URLs).
fn inline_svg(svg: &str) -> String {
    let start = svg.find("<svg").unwrap_or(0);
    svg[start..].replace(" xmlns=\"http://www.w3.org/2000/svg\"", "").replace(" xmlns:xlink=\"http://www.w3.org/1999/xlink\"", "").trim_end().to_string()
}

fn figure_error(e: super::FigureError) -> Error {
    Error::Internal(format!("drawing the report's figures: {}", e.message))
}

/// Section `figures`: Figs. 2–5.
fn figures_section(out: &mut String, r: &Report<'_>) -> Result<()> {
    out.push_str("<section id=\"figures\">\n<h2>Figures 2–5 of this run</h2>\n");
    for (name, svg) in super::compose::paper_figures(r.run, r.config).map_err(figure_error)? {
        let id = name.trim_end_matches(".svg");
        out.push_str(&format!("<figure id=\"{id}\">{}</figure>\n", inline_svg(&svg)));
    }
    out.push_str("</section>\n");
    Ok(())
}

/// Section `diagnostics`: per subsystem and solve, the numbers of the page's diagnostics card.
fn diagnostics_section(out: &mut String, r: &Report<'_>) {
    let run = r.run;
    let labels = solve_labels(run);
    out.push_str("<section id=\"diagnostics\">\n<h2>Diagnostics</h2>\n<p>Whether the data can determine the answer: the singular values of [Χ 𝒰] (TLS decides by the last two), the conditioning, the rank of [X0P2; U0] (n + m are needed), the order of persistent excitation of the input, and eq. (46), the RMS of the prefiltered exciting signal over the raw one.</p>\n");
    out.push_str("<table id=\"diagnostics-table\">\n<thead><tr><th scope=\"col\"></th>");
    for l in &labels {
        out.push_str(&format!("<th scope=\"col\" data-col=\"{0}\">{0}</th>", escape(l)));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    type Row = (&'static str, &'static str, fn(&crate::solver::Diagnostics) -> Option<Cell>);
    enum Cell {
        Number(f64),
        Text(String),
    }
    let rows: [Row; 7] = [
        ("sv2", "2nd-smallest singular value of [Χ 𝒰]", |d| d.singular_values.len().checked_sub(2).and_then(|i| d.singular_values.get(i)).map(|x| Cell::Number(*x))),
        ("sv1", "smallest singular value of [Χ 𝒰]", |d| d.singular_values.last().map(|x| Cell::Number(*x))),
        ("condX", "cond(Χ)", |d| Some(Cell::Number(d.condition_x))),
        ("condT", "cond(T)", |d| Some(Cell::Number(d.condition_t))),
        ("size", "equations × unknowns", |d| Some(Cell::Text(format!("{} × {}", d.equations, d.unknowns)))),
        ("rank", "rank [X0P2; U0] (n + m needed)", |d| d.informativity.as_ref().map(|i| Cell::Text(format!("{} of {}", i.regressor_rank, i.regressor_rank_needed)))),
        ("pe", "order of persistent excitation of u", |d| d.informativity.as_ref().map(|i| Cell::Text(format!("{} (depth {})", i.excitation_order, i.excitation_depth_tested)))),
    ];
    for (s, sub) in run.subsystems.iter().enumerate().take(2) {
        out.push_str(&format!("<tr class=\"group\"><th colspan=\"{}\" scope=\"colgroup\">subsystem {}</th></tr>\n", labels.len() + 1, s + 1));
        for (key, name, get) in &rows {
            out.push_str(&format!("<tr><th scope=\"row\">{}</th>", escape(name)));
            for l in &labels {
                let attrs = format!(" data-col=\"{}\" data-metric=\"{key}{}\"", escape(l), s + 1);
                match sub.solves.iter().find(|v| v.label == *l).and_then(|v| v.outcome.as_ref()).and_then(|o| get(&o.diagnostics)) {
                    Some(Cell::Number(x)) => out.push_str(&num_cell(x, &attrs)),
                    Some(Cell::Text(t)) => out.push_str(&format!("<td class=\"num\"{attrs}>{}</td>", escape(&t))),
                    None => out.push_str(&format!("<td class=\"na\"{attrs}>–</td>")),
                }
            }
            out.push_str("</tr>\n");
        }
        out.push_str("<tr><th scope=\"row\">eq. (46): RMS(VΦ) / RMS(V)</th>");
        out.push_str(&format!("<td class=\"num\" colspan=\"{}\" data-value=\"{}\" data-metric=\"ratio{}\">{}</td></tr>\n", labels.len().max(1), exact(sub.excitation_ratio), s + 1, sig4(sub.excitation_ratio)));
    }
    out.push_str("</tbody>\n</table>\n<ul class=\"notes\" id=\"diagnostics-warnings\">\n");
    if run.warnings.is_empty() {
        out.push_str("<li>No warnings (eq. (46) satisfied).</li>\n");
    }
    for w in &run.warnings {
        out.push_str(&format!("<li class=\"warning\">⚠ {}</li>\n", escape(w)));
    }
    out.push_str("</ul>\n</section>\n");
}

/// Section `montecarlo`: per solve and subsystem, median [10 %, 90 %] of every metric, and the
/// distributions' figure.
fn montecarlo_section(out: &mut String, r: &Report<'_>, mc: &MonteCarloResult) -> Result<()> {
    out.push_str(&format!(
        "<section id=\"montecarlo\">\n<h2>Monte Carlo: {} seeds</h2>\n<p>The same setting over {} seeds, varying {}: per solve the median [10 %, 90 %] of each metric over the seeds whose solve succeeded.</p>\n",
        mc.seeds,
        mc.seeds,
        match mc.vary {
            crate::studies::Vary::Noise => "the noise seed",
            crate::studies::Vary::Excitation => "the excitation seed",
            crate::studies::Vary::Both => "the noise and the excitation seeds",
        }
    ));
    for s in 0..2 {
        out.push_str(&format!("<table id=\"montecarlo-sub{}\">\n<caption>subsystem {}</caption>\n<thead><tr><th scope=\"col\">solve</th>", s + 1, s + 1));
        for (k, name) in METRIC_NAMES.iter().enumerate() {
            out.push_str(&format!("<th scope=\"col\" data-metric=\"{}\">{name}{}</th>", METRICS[s * 5 + k], s + 1));
        }
        out.push_str("<th scope=\"col\">failed</th><th scope=\"col\">unstable</th></tr></thead>\n<tbody>\n");
        for solve in &mc.solves {
            let Some(sub) = solve.subsystems.get(s) else { continue };
            out.push_str(&format!("<tr><th scope=\"row\">{}</th>", escape(&solve.label)));
            for k in 0..5 {
                let attrs = format!(" data-col=\"{}\" data-metric=\"{}\"", escape(&solve.label), METRICS[s * 5 + k]);
                out.push_str(&quantile_cell(sub.metrics.get(k).and_then(Option::as_ref), &attrs));
            }
            out.push_str(&format!("<td class=\"num\" data-value=\"{0}\">{0}</td><td class=\"num\" data-value=\"{1}\">{1}</td></tr>\n", sub.failures, sub.unstable));
        }
        out.push_str("</tbody>\n</table>\n");
    }
    let notes: Vec<&str> = mc.paper_notes.iter().map(|n| n.text.as_str()).chain(mc.stability_notes.iter().map(String::as_str)).collect();
    if !notes.is_empty() || !mc.failed_runs.is_empty() {
        out.push_str("<ul class=\"notes\" id=\"montecarlo-notes\">\n");
        for n in notes {
            out.push_str(&format!("<li>{}</li>\n", escape(n)));
        }
        if let Some((seed, why)) = mc.failed_runs.first() {
            out.push_str(&format!("<li>{} runs failed entirely, e.g. seed {seed}: {}</li>\n", mc.failed_runs.len(), escape(why)));
        }
        out.push_str("</ul>\n");
    }
    let this_seed = Some(r.run);
    let svg = super::compose::montecarlo_figure(mc, this_seed, crate::studies::is_paper_setting(r.config)).map_err(figure_error)?;
    out.push_str(&format!("<figure id=\"montecarlo-figure\">{}</figure>\n</section>\n", inline_svg(&svg)));
    Ok(())
}

/// Section `validation`: every gain on the nonlinear robot.
fn validation_section(out: &mut String, r: &Report<'_>, v: &ValidationResult) -> Result<()> {
    let s = v.settings;
    out.push_str(&format!(
        "<section id=\"validation\">\n<h2>The gains on the nonlinear robot</h2>\n<p>Each gain applied to the nonlinear robot from a {}° tilt, without excitation or noise, for {} s; the robot falls when |θb| exceeds {}°.</p>\n",
        Num(s.tilt_deg),
        Num(s.horizon),
        Num(s.bound_deg)
    ));
    out.push_str(&format!("<table id=\"validation-table\">\n<thead><tr><th scope=\"col\">gain</th><th scope=\"col\">kind</th><th scope=\"col\">verdict</th><th scope=\"col\">fall time (s)</th><th scope=\"col\">settling time (s)</th><th scope=\"col\">overshoot (%)</th><th scope=\"col\">peak |θb| after {} s (°)</th><th scope=\"col\">its model says</th></tr></thead>\n<tbody>\n", crate::studies::LATE_PEAK_FROM));
    for run in &v.runs {
        let kind = match run.kind {
            crate::studies::GainKind::Identified => "identified",
            crate::studies::GainKind::Initial => "initial F0",
            crate::studies::GainKind::Model => "model-based",
        };
        let vd = &run.verdict;
        let col = escape(&run.label);
        let opt = |x: Option<f64>, key: &str| match x {
            Some(x) => num_cell(x, &format!(" data-col=\"{col}\" data-metric=\"{key}\"")),
            None => format!("<td class=\"na\" data-col=\"{col}\" data-metric=\"{key}\">–</td>"),
        };
        out.push_str(&format!(
            "<tr><th scope=\"row\">{col}</th><td>{kind}</td><td class=\"{}\" data-col=\"{col}\" data-metric=\"verdict\">{}</td>{}{}{}{}<td data-col=\"{col}\" data-metric=\"model\">{}</td></tr>\n",
            if vd.stays_up { "" } else { "unstable" },
            if vd.stays_up { "stays up" } else { "falls" },
            opt(vd.fall_time, "fallTime"),
            opt(vd.settling_time, "settlingTime"),
            num_cell(vd.overshoot_percent, &format!(" data-col=\"{col}\" data-metric=\"overshoot\"")),
            opt(vd.late_peak_deg, "latePeak"),
            crate::studies::model_reading(vd)
        ));
    }
    out.push_str("</tbody>\n</table>\n");
    if !v.skipped.is_empty() {
        out.push_str("<ul class=\"notes\">\n");
        for (l, why) in &v.skipped {
            out.push_str(&format!("<li>not validated: {} ({})</li>\n", escape(l), escape(why)));
        }
        out.push_str("</ul>\n");
    }
    let selected = r.run.selected.as_str();
    let svg = super::compose::validation_figure(v, &[selected], Some(selected), &r.config.robot).map_err(figure_error)?;
    out.push_str(&format!("<figure id=\"validation-figure\">{}</figure>\n</section>\n", inline_svg(&svg)));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escaping_leaves_no_markup() {
        assert_eq!(escape("<script>alert('x')</script> & \"q\""), "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; &quot;q&quot;");
    }

    #[test]
    fn only_http_page_addresses_are_linked() {
        assert_eq!(page_address("https://example.org/ddpp/#preset=d").unwrap().as_deref(), Some("https://example.org/ddpp/"));
        assert_eq!(page_address("#preset=d").unwrap(), None);
        assert_eq!(page_address("preset=d").unwrap(), None);
        for bad in ["javascript:alert(1)#x", "data:text/html,<b>#x", "https://a.org/\"onmouseover=x#y", "https:///path#x", "ftp://a.org/#x"] {
            let e = page_address(bad).unwrap_err();
            assert!(e.to_string().starts_with("link "), "{bad}: {e}");
        }
    }

    #[test]
    fn four_digits_as_the_table_prints() {
        assert_eq!(sig4(0.046_623), "0.04662");
        assert_eq!(sig4(29.3241), "29.32");
        assert_eq!(sig4(1.5e-5), "1.500e-5");
        assert_eq!(sig4(0.0), "0");
        assert_eq!(exact(f64::NAN), "NaN");
    }
}
