//! The names, labels and limits a face shows or checks before it asks the core, gathered in one
//! value from the rules that own them: the page reads it once (the lab module's `schema()`)
//! instead of keeping copies of its own.
//!
//! It holds: the robot's states (name, unit, what), the five study metrics and the ten Table 2
//! rows, the estimators' labels, the panels an embedded page may show, the studies' limits, the
//! ranges of the validation on the plant, and the limits of an own-data file. Every entry is
//! read from the constant that the rule itself checks, so the copies cannot drift apart.

use serde_json::{json, Value};

/// Most values (prefilter orders or noise factors) of one sweep request at the boundary: a
/// sweep's records are kept for every value, so the boundary refuses longer lists.
pub const MAX_SWEEP_VALUES: usize = 200;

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

/// The schema as one JSON value:
///
/// ```text
/// { states:     [{name, unit, what}]                  the six states of x, in order
///   subsystems: [[i]]                                 the states of each subsystem
///   metrics:    [{key, symbol, unit, what}]           the five metrics of a subsystem, in record order
///   table2:     [{sub, key, paper, label}]            Table 2's ten rows (key: of a result's metrics,
///                                                     paper: of paperTable())
///   estimators: [{name, label}]                       every method
///   panels:     [name]                                what an embedded page may show
///   studies:    {maxSeeds, maxValues, maxNoiseSteps, maxSeedIndex, vary: [..], axes: [..],
///                sweepMetrics: [k]}
///   validation: [{key, lo, hi, unit}]                 the settings of the validation on the plant
///   dataset:    {maxBytes, maxRows, maxColumns, maxCells, maxStates} }
/// ```
pub fn schema() -> Value {
    use crate::figures::from_studies::{METRIC_DESCRIPTIONS, METRIC_SYMBOLS, METRIC_UNITS};
    use crate::studies::METRIC_KEYS;
    let states: Vec<Value> = (0..6)
        .map(|i| json!({ "name": crate::robot::STATE_NAMES[i], "unit": crate::robot::STATE_UNITS[i], "what": crate::figures::from_run::STATE_DESCRIPTIONS[i] }))
        .collect();
    let metrics: Vec<Value> = (0..5).map(|k| json!({ "key": METRIC_KEYS[k], "symbol": METRIC_SYMBOLS[k], "unit": METRIC_UNITS[k], "what": METRIC_DESCRIPTIONS[k] })).collect();
    let table2: Vec<Value> = (0..2)
        .flat_map(|sub| (0..5).map(move |k| json!({ "sub": sub, "key": METRIC_KEYS[k], "paper": crate::studies::METRICS[sub * 5 + k], "label": table2_label(METRIC_SYMBOLS[k], sub) })))
        .collect();
    let estimators: Vec<Value> = crate::solver::METHODS.iter().map(|m| json!({ "name": m.name(), "label": m.label() })).collect();
    let validation: Vec<Value> = crate::studies::SETTING_RANGES.iter().map(|(key, lo, hi, unit)| json!({ "key": key, "lo": lo, "hi": hi, "unit": unit })).collect();
    json!({
        "states": states,
        "subsystems": crate::robot::SUBSYSTEM_STATES,
        "metrics": metrics,
        "table2": table2,
        "estimators": estimators,
        "panels": crate::urlstate::EMBED_PANELS,
        "studies": {
            "maxSeeds": crate::studies::MAX_SEEDS,
            "maxValues": MAX_SWEEP_VALUES,
            "maxNoiseSteps": crate::studies::MAX_NOISE_STEPS,
            "maxSeedIndex": MAX_SEED_INDEX,
            "vary": ["noise", "excitation", "both"],
            "axes": ["prefilterOrder", "noiseScale"],
            "sweepMetrics": crate::figures::compose::STUDY_METRICS,
        },
        "validation": validation,
        "dataset": {
            "maxBytes": crate::dataset::MAX_BYTES,
            "maxRows": crate::dataset::MAX_ROWS,
            "maxColumns": crate::dataset::MAX_COLUMNS,
            "maxCells": crate::dataset::MAX_CELLS,
            "maxStates": crate::solver::MAX_STATES,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table2_labels_put_the_subsystem_inside_the_parenthesis() {
        assert_eq!(table2_label("δλ(Ad)", 0), "δλ(Ad1)");
        assert_eq!(table2_label("ΔG", 1), "ΔG2");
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
