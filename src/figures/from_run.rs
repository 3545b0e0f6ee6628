//! The adapter from a run to the charts' inputs: channels of the flat sample-major
//! [`Series`] buffers (borrowed, not copied), the data-window band in seconds, titles, labels,
//! colours and units. No numerics: everything drawn was computed by the experiment.
//!
//! | function | paper figure | panel |
//! |---|---|---|
//! | [`noise`] | Fig. 2 | measurement noise ε on one state, raw and prefiltered |
//! | [`excitation`] | Fig. 3 | exciting signal v1 or v2 (V), raw and prefiltered |
//! | [`response`] | Fig. 4 | one state, measured and true |
//! | [`pole_map`] | Fig. 5 | desired, initial and achieved poles of one subsystem |
//!
//! An index out of range (a state ≥ 6, a subsystem ≥ 2) gives a panel without data (drawn as
//! "no data"), never a panic.

use crate::config::Config;
use crate::experiment::{RunResult, Series, SubsystemResult};
use crate::robot::{STATE_NAMES, STATE_UNITS};

use super::palette;
use super::polemap::{PoleMap, PoleSet};
use super::timeseries::{Line, Samples, TimeSeries};

/// The states whose measurement noise Fig. 2 shows: θw, θb and φ (the noisy ones in \[SY17\]).
pub const NOISE_STATES: [usize; 3] = [0, 1, 4];

/// What each state of `x = [θw, θb, θ̇w, θ̇b, φ, φ̇]` is, for titles.
pub const STATE_DESCRIPTIONS: [&str; 6] = ["wheel angle", "body pitch", "wheel rate", "pitch rate", "yaw angle", "yaw rate"];

/// Channel `index` of a flat series (empty when out of range).
pub fn channel(series: &Series, index: usize) -> Samples<'_> {
    Samples::channel(&series.data, series.width, index)
}

/// The data window `[i·h, (i + N)·h]` (s) of `config.experiment.window` and `config.sampling_period`.
pub fn window_band(config: &Config) -> Option<[f64; 2]> {
    let h = config.sampling_period;
    let w = &config.experiment.window;
    let start = w.start as f64 * h;
    let end = (w.start as f64 + w.length as f64) * h;
    (start.is_finite() && end.is_finite()).then_some([start, end])
}

/// Name, unit and description of state `i` ("θb", "rad", "body pitch").
fn state(i: usize) -> (String, &'static str, &'static str) {
    match (STATE_NAMES.get(i), STATE_UNITS.get(i), STATE_DESCRIPTIONS.get(i)) {
        (Some(n), Some(u), Some(d)) => ((*n).to_string(), u, d),
        _ => (format!("x{}", i + 1), "", "no such state"),
    }
}

/// Fig. 2: the measurement noise on state `state` (an index into x), raw and after the
/// prefilter of order M (rad or rad/s).
pub fn noise<'a>(run: &'a RunResult, config: &Config, state_index: usize) -> TimeSeries<'a> {
    let (name, unit, what) = state(state_index);
    let pf = &run.prefiltered;
    TimeSeries {
        title: format!("Noise on {name} ({what})"),
        quantity: format!("ε {name}"),
        unit: unit.to_string(),
        lines: vec![
            Line::new("raw", &run.time, channel(&run.noise, state_index), palette::LIGHT_GREY).width(1.0),
            Line::new(format!("prefiltered, M = {}", pf.order), &pf.noise_time, channel(&pf.noise, state_index), palette::BLUE).width(1.5),
        ],
        band: window_band(config),
        log_y: false,
        x_in_samples: false,
    }
}

/// Fig. 3: the exciting signal v_{input+1} (V), raw and after the prefilter.
pub fn excitation<'a>(run: &'a RunResult, config: &Config, input: usize) -> TimeSeries<'a> {
    let pf = &run.prefiltered;
    let name = format!("v{}", input + 1);
    TimeSeries {
        title: format!("Exciting signal {name} (input of subsystem {})", input + 1),
        quantity: name,
        unit: "V".to_string(),
        lines: vec![
            // v has K samples, the time K + 1: the line takes the shorter.
            Line::new("raw", &run.time, channel(&run.excitation, input), palette::LIGHT_GREY).width(1.0),
            Line::new(format!("prefiltered, M = {}", pf.order), &pf.excitation_time, channel(&pf.excitation, input), palette::VERMILLION).width(1.5),
        ],
        band: window_band(config),
        log_y: false,
        x_in_samples: false,
    }
}

/// Fig. 4: the closed-loop response of state `state_index`, measured (when the measurement
/// differs from the true state: noise, or the rig's encoder and backward difference) and true
/// (rad or rad/s).
pub fn response<'a>(run: &'a RunResult, config: &Config, state_index: usize) -> TimeSeries<'a> {
    let (name, unit, what) = state(state_index);
    let noisy = channel(&run.measured, state_index).iter().zip(channel(&run.states, state_index).iter()).any(|(m, x)| (m - x).abs() > 0.0);
    let mut lines = Vec::with_capacity(2);
    if noisy {
        lines.push(Line::new("measured", &run.time, channel(&run.measured, state_index), palette::LIGHT_GREY).width(1.0));
    }
    lines.push(Line::new("true", &run.time, channel(&run.states, state_index), palette::GREEN).width(1.6));
    TimeSeries { title: format!("{name} ({what})"), quantity: name, unit: unit.to_string(), lines, band: window_band(config), log_y: false, x_in_samples: false }
}

/// Fig. 5: the pole map of subsystem `subsystem` (0 or 1): its desired poles, the initial gain's
/// closed-loop poles and every solve that succeeded, the selected one emphasised. Not zoomed and
/// nothing highlighted; set [`PoleMap::zoom`] and [`PoleMap::highlight`] as the page needs.
pub fn pole_map(run: &RunResult, subsystem: usize) -> PoleMap<'_> {
    let Some(sub) = run.subsystems.get(subsystem) else {
        return PoleMap { title: format!("Subsystem {} (no result)", subsystem + 1), desired: &[], initial: &[], solves: Vec::new(), clouds: Vec::new(), zoom: false, highlight: None, previous: &[], marker_scale: 1.0 };
    };
    PoleMap { title: subsystem_title(subsystem, sub), desired: &sub.desired_poles, initial: &sub.initial_poles, solves: solve_sets(run, sub), clouds: Vec::new(), zoom: false, highlight: None, previous: &[], marker_scale: 1.0 }
}

/// "Subsystem 1 (θw, θb, θ̇w, θ̇b)".
fn subsystem_title(index: usize, sub: &SubsystemResult) -> String {
    let names: Vec<&str> = sub.states.iter().filter_map(|&i| STATE_NAMES.get(i).copied()).collect();
    format!("Subsystem {} ({})", index + 1, names.join(", "))
}

/// The solves that have an outcome, the selected one marked.
fn solve_sets<'a>(run: &RunResult, sub: &'a SubsystemResult) -> Vec<PoleSet<'a>> {
    sub.solves
        .iter()
        .filter_map(|s| s.outcome.as_ref().map(|o| PoleSet::new(s.label.clone(), &o.closed_loop_poles, s.id() == run.selected_solve)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn the_window_band_is_in_seconds() {
        let mut c = Config { sampling_period: 0.1, ..Config::default() };
        c.experiment.window.start = 50;
        c.experiment.window.length = 400;
        let [a, b] = window_band(&c).unwrap_or([f64::NAN; 2]);
        assert!((a - 5.0).abs() < 1e-12 && (b - 45.0).abs() < 1e-12);
    }

    #[test]
    fn channel_picks_one_value_per_sample() {
        let s = Series { width: 3, data: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0] };
        assert_eq!(channel(&s, 1).iter().collect::<Vec<_>>(), vec![2.0, 5.0]);
        assert!(channel(&s, 3).is_empty());
        assert!(channel(&Series::default(), 0).is_empty());
    }

    #[test]
    fn an_unknown_state_has_no_unit_and_says_so() {
        let (name, unit, what) = state(9);
        assert_eq!((name.as_str(), unit, what), ("x10", "", "no such state"));
        assert_eq!(state(3), ("θ̇b".to_string(), "rad/s", "pitch rate"));
    }
}
