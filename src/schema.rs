//! The names, labels and limits a face shows or checks before it asks the core, gathered in one
//! value from the rules that own them: the page reads it once (the lab module's `schema()`)
//! instead of keeping copies of its own.
//!
//! It holds: the robot's states (name, unit, what), the five study metrics and the ten Table 2
//! rows, the estimators' labels, the panels an embedded page may show, the studies' limits, the
//! ranges of the validation on the plant, and the limits of an own-data file. Every entry is
//! read from the constant that the rule itself checks, so the copies cannot drift apart.

/// Most values (prefilter orders or noise factors) of one sweep request at the boundary: a
/// sweep's records are kept for every value, so the boundary refuses longer lists.
pub const MAX_SWEEP_VALUES: usize = 200;

/// Most runs (values × seeds) of one sweep in the page: its accumulator keeps the five metrics
/// of each solve and subsystem per run (~0.4 KB), so 100 000 runs hold ~40 MB of the module's
/// memory (which never shrinks) and take ~45 s on two cores; the seed and value limits alone
/// would allow 2 million runs, more than the module's memory takes. The page's Sweep refuses
/// more (and the page checks it before it starts); the CLI, native, has no such limit.
pub const MAX_SWEEP_RUNS: usize = 100_000;

/// Largest seed index a study takes (seeds are 32-bit).
pub const MAX_SEED_INDEX: u32 = u32::MAX;

/// The label of Table 2 row `k` of subsystem `sub` (0-based): the metric's symbol with the
/// subsystem's number inside its last parenthesis (`δλ(Ad1)`) or after it (`ΔA1`).
pub fn table2_label(symbol: &str, sub: usize) -> String {
    let n = sub + 1;
    match symbol.strip_suffix(')') {
        Some(head) => format!("{head}{n})"),
        None => format!("{symbol}{n}"),
    }
}

/// The schema as JSON text:
///
/// ```text
/// { states:     [{name, unit, what}]                  the six states of x, in order
///   subsystems: [[i]]                                 the states of each subsystem
///   metrics:    [{key, symbol, unit, what}]           the five metrics of a subsystem, in record order
///   table2:     [{sub, key, paper, label}]            Table 2's ten rows (key: of a result's metrics,
///                                                     paper: of paperTable())
///   estimators: [{name, label}]                       every method
///   paperEstimators: [label]                          the estimators of the paper (LS, TLS)
///   panels:     [name]                                what an embedded page may show
///   lesson:     {maxBytes}                            the largest lesson file
///   studies:    {maxSeeds, maxValues, maxSweepRuns, maxNoiseSteps, maxSeedIndex, vary: [..], axes: [..],
///                sweepMetrics: [k]}
///   validation: [{key, lo, hi, unit}]                 the settings of the validation on the plant
///   plant:      {latePeakFrom}                        the time (s) from which a verdict's late peak reads
///   damping:    {zetaMax, settlingConstants}          a pole pair typed as ζ, ωn: ζ's upper limit, ts = k/(ζωn)
///   dataset:    {maxBytes, maxRows, maxColumns, maxCells, maxStates} }
/// ```
pub fn schema_json() -> String {
    use crate::figures::from_studies::{METRIC_DESCRIPTIONS, METRIC_SYMBOLS, METRIC_UNITS};
    use crate::studies::METRIC_KEYS;
    let mut w = Json(String::with_capacity(3000));
    w.open('{');
    w.key("states");
    w.open('[');
    for i in 0..6 {
        w.open('{');
        w.text("name", crate::robot::STATE_NAMES[i]);
        w.text("unit", crate::robot::STATE_UNITS[i]);
        w.text("what", crate::figures::from_run::STATE_DESCRIPTIONS[i]);
        w.close('}');
    }
    w.close(']');
    w.key("subsystems");
    w.open('[');
    for states in crate::robot::SUBSYSTEM_STATES {
        w.numbers(states);
    }
    w.close(']');
    w.key("metrics");
    w.open('[');
    for k in 0..5 {
        w.open('{');
        w.text("key", METRIC_KEYS[k]);
        w.text("symbol", METRIC_SYMBOLS[k]);
        w.text("unit", METRIC_UNITS[k]);
        w.text("what", METRIC_DESCRIPTIONS[k]);
        w.close('}');
    }
    w.close(']');
    w.key("table2");
    w.open('[');
    for sub in 0..2 {
        for k in 0..5 {
            w.open('{');
            w.number("sub", sub as f64);
            w.text("key", METRIC_KEYS[k]);
            w.text("paper", crate::studies::METRICS[sub * 5 + k]);
            w.text("label", &table2_label(METRIC_SYMBOLS[k], sub));
            w.close('}');
        }
    }
    w.close(']');
    w.key("estimators");
    w.open('[');
    for m in crate::solver::METHODS {
        w.open('{');
        w.text("name", m.name());
        w.text("label", m.label());
        w.close('}');
    }
    w.close(']');
    let paper: Vec<&str> = crate::solver::METHODS.iter().filter(|m| m.in_paper()).map(|m| m.label()).collect();
    w.texts("paperEstimators", &paper);
    w.texts("panels", &crate::urlstate::EMBED_PANELS);
    w.key("lesson");
    w.open('{');
    w.number("maxBytes", crate::lesson::MAX_BYTES as f64);
    w.close('}');
    w.key("studies");
    w.open('{');
    w.number("maxSeeds", crate::studies::MAX_SEEDS as f64);
    w.number("maxValues", MAX_SWEEP_VALUES as f64);
    w.number("maxSweepRuns", MAX_SWEEP_RUNS as f64);
    w.number("maxNoiseSteps", crate::studies::MAX_NOISE_STEPS as f64);
    w.number("maxSeedIndex", f64::from(MAX_SEED_INDEX));
    w.texts("vary", &VARY);
    w.texts("axes", &AXES);
    w.key("sweepMetrics");
    w.numbers(&crate::figures::compose::STUDY_METRICS);
    w.close('}');
    w.key("validation");
    w.open('[');
    for (key, lo, hi, unit) in crate::studies::SETTING_RANGES {
        w.open('{');
        w.text("key", key);
        w.number("lo", lo);
        w.number("hi", hi);
        w.text("unit", unit);
        w.close('}');
    }
    w.close(']');
    w.key("plant");
    w.open('{');
    w.number("latePeakFrom", crate::studies::LATE_PEAK_FROM);
    w.close('}');
    w.key("damping");
    w.open('{');
    w.number("zetaMax", crate::design::MAX_DAMPING);
    w.number("settlingConstants", crate::design::SETTLING_TIME_CONSTANTS);
    w.close('}');
    w.key("dataset");
    w.open('{');
    w.number("maxBytes", crate::dataset::MAX_BYTES as f64);
    w.number("maxRows", crate::dataset::MAX_ROWS as f64);
    w.number("maxColumns", crate::dataset::MAX_COLUMNS as f64);
    w.number("maxCells", crate::dataset::MAX_CELLS as f64);
    w.number("maxStates", crate::solver::MAX_STATES as f64);
    w.close('}');
    w.close('}');
    w.0.pop(); // the separator after the last value
    w.0
}

/// What a Monte Carlo study may vary (the names [`crate::studies::Vary::parse`] takes).
pub const VARY: [&str; 3] = ["noise", "excitation", "both"];
/// What a sweep may move (the names the boundary's `axis` takes).
pub const AXES: [&str; 2] = ["prefilterOrder", "noiseScale"];

/// The schema's JSON text as it is written: every value is followed by a comma, which a closing
/// bracket replaces. Plain pushes rather than serde_json's `Value`, which would cost the module
/// several times the code; every entry is a fixed name or a finite number.
struct Json(String);

impl Json {
    fn open(&mut self, bracket: char) {
        self.0.push(bracket);
    }

    fn close(&mut self, bracket: char) {
        if self.0.ends_with(',') {
            self.0.pop();
        }
        self.0.push(bracket);
        self.0.push(',');
    }

    fn key(&mut self, name: &str) {
        self.string(name);
        self.0.push(':');
    }

    /// A JSON string (escaped: quotes, backslashes and control characters).
    fn string(&mut self, text: &str) {
        self.0.push('"');
        for c in text.chars() {
            match c {
                '"' => self.0.push_str("\\\""),
                '\\' => self.0.push_str("\\\\"),
                c if (c as u32) < 0x20 => self.0.push_str(&format!("\\u{:04x}", c as u32)),
                c => self.0.push(c),
            }
        }
        self.0.push('"');
    }

    fn text(&mut self, name: &str, value: &str) {
        self.key(name);
        self.string(value);
        self.0.push(',');
    }

    fn texts(&mut self, name: &str, values: &[&str]) {
        self.key(name);
        self.open('[');
        for v in values {
            self.string(v);
            self.0.push(',');
        }
        self.close(']');
    }

    fn number(&mut self, name: &str, value: f64) {
        self.key(name);
        self.value(value);
    }

    /// A number (the schema's are finite; a non-finite one would be written as null).
    fn value(&mut self, x: f64) {
        if x.is_finite() {
            self.0.push_str(&x.to_string());
        } else {
            self.0.push_str("null");
        }
        self.0.push(',');
    }

    fn numbers(&mut self, values: &[usize]) {
        self.open('[');
        for &v in values {
            self.value(v as f64);
        }
        self.close(']');
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table2_labels_put_the_subsystem_inside_the_parenthesis() {
        assert_eq!(table2_label("δλ(Ad)", 0), "δλ(Ad1)");
        assert_eq!(table2_label("ΔG", 1), "ΔG2");
    }

    fn schema() -> serde_json::Value {
        serde_json::from_str(&schema_json()).expect("the schema is JSON")
    }

    #[test]
    fn names_and_numbers_are_written_as_json() {
        let mut w = Json(String::new());
        w.open('{');
        w.text("a", "x\"y\\z\n");
        w.number("b", -60.0);
        w.number("c", 0.5);
        w.texts("d", &[]);
        w.close('}');
        w.0.pop();
        assert_eq!(w.0, r#"{"a":"x\"y\\z\u000a","b":-60,"c":0.5,"d":[]}"#);
        let back: serde_json::Value = serde_json::from_str(&w.0).expect("JSON");
        assert_eq!(back["a"], "x\"y\\z\n");
    }

    #[test]
    fn the_schema_lists_table2_rows_with_the_paper_keys_of_their_subsystem() {
        let s = schema();
        let rows = s["table2"].as_array().map(Vec::len);
        assert_eq!(rows, Some(10));
        assert_eq!(s["table2"][5]["paper"], "dlAd2");
        assert_eq!(s["table2"][5]["sub"], 1);
        assert_eq!(s["table2"][5]["label"], "δλ(Ad2)");
        assert_eq!(s["table2"][9]["key"], "impulseError");
        assert_eq!(s["states"][3]["unit"], "rad/s");
    }

    #[test]
    fn the_schema_names_every_vary_and_axis_the_studies_parse() {
        let s = schema();
        for v in s["studies"]["vary"].as_array().into_iter().flatten() {
            assert!(crate::studies::Vary::parse(v.as_str().unwrap_or(""), "vary").is_ok(), "{v}");
        }
        assert!(crate::studies::Vary::parse("neither", "vary").is_err());
        assert_eq!(s["studies"]["maxSeeds"], crate::studies::MAX_SEEDS);
        assert_eq!(s["studies"]["maxSweepRuns"], MAX_SWEEP_RUNS);
    }

    #[test]
    fn the_lesson_limit_is_the_one_check_lesson_refuses_above() {
        let max = usize::try_from(schema()["lesson"]["maxBytes"].as_u64().unwrap_or(0)).unwrap_or(0);
        let err = crate::lesson::check_lesson(&" ".repeat(max + 1)).expect_err("one byte too long");
        assert!(err.to_string().contains(&format!("at most {max}")), "{err}");
        // At the limit the size is not what is refused (the text is not a lesson).
        let at = crate::lesson::check_lesson(&" ".repeat(max)).expect_err("blank text");
        assert!(!at.to_string().contains("at most"), "{at}");
    }

    #[test]
    fn the_validation_ranges_are_the_ones_validate_checks() {
        let s = schema();
        for r in s["validation"].as_array().into_iter().flatten() {
            let key = r["key"].as_str().unwrap_or("");
            let hi = r["hi"].as_f64().unwrap_or(f64::NAN);
            let mut settings = serde_json::json!({ "tiltDeg": 5.0, "horizon": 10.0, "boundDeg": 30.0 });
            // Just above the top of its range is refused, naming the setting.
            settings[key] = serde_json::json!(hi + 0.5);
            let parsed: crate::studies::ValidationSettings = serde_json::from_value(settings).expect("settings");
            let err = parsed.validate().expect_err("above the range");
            assert!(err.to_string().starts_with(&format!("validation.{key}")), "{err}");
        }
    }
}
