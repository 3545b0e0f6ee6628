//! Lessons (src/lesson.rs): every claim of the built-in lesson, "The paper in about 10 steps"
//! (www/lessons/paper.json), holds on the numbers its step computes, so that a caption cannot
//! drift from the code; the claims discriminate (the opposite claim fails); the example lesson
//! of docs/lessons.md is valid and true; a bad lesson is refused naming the step and the field.

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

use ddpp::lesson::{check_lesson, Lesson};

const PAPER: &str = include_str!("../../www/lessons/paper.json");
const EXAMPLE: &str = include_str!("../../www/lessons/example.json");

fn paper() -> Lesson {
    check_lesson(PAPER).unwrap()
}

#[test]
fn the_built_in_lesson_walks_the_paper_and_every_step_makes_a_claim() {
    let l = paper();
    assert_eq!(l.title, "The paper in about 10 steps");
    assert!((9..=12).contains(&l.steps.len()), "{} steps", l.steps.len());
    for (i, s) in l.steps.iter().enumerate() {
        assert!(
            !s.claims.is_empty(),
            "step {} ({}) makes no claim its numbers check",
            i + 1,
            s.title
        );
    }
    // The failures it shows: ten times the noise, and the rig's measurement.
    assert!(l
        .steps
        .iter()
        .any(|s| s.setting.contains("experiment.noiseScale=10")));
    assert!(l
        .steps
        .iter()
        .any(|s| s.setting.contains("experiment.measurement.kind=rig")));
    // One step on the robot, one over seeds.
    assert!(l.steps.iter().any(|s| s.tab == "plant"));
    assert!(l
        .steps
        .iter()
        .any(|s| s.montecarlo.map(|m| m.seeds) == Some(200)));
}

#[test]
fn the_example_lesson_is_valid() {
    let l = check_lesson(EXAMPLE).unwrap();
    assert!(!l.steps.is_empty());
}

#[test]
fn a_bad_setting_is_refused_naming_the_step_and_the_field() {
    let mut v: serde_json::Value = serde_json::from_str(EXAMPLE).unwrap();
    v["steps"][1]["setting"] = "experiment.noiseScale=loud".into();
    let e = check_lesson(&v.to_string()).unwrap_err().to_string();
    assert!(
        e.starts_with("step 2: setting.experiment.noiseScale") && e.contains("loud"),
        "{e}"
    );
    v["steps"][1]["setting"] = "solver.prefilter.order=0".into();
    let e = check_lesson(&v.to_string()).unwrap_err().to_string();
    assert!(
        e.starts_with("step 2: setting.solver.prefilter.order"),
        "{e}"
    );
}

/// Runs every step (two of them a 200-seed Monte Carlo): native only.
#[cfg(not(target_arch = "wasm32"))]
mod claims {
    use super::*;
    use ddpp::lesson::{evaluate, Comparison};

    #[test]
    fn every_claim_of_the_built_in_lesson_holds() {
        let checks = evaluate(&paper()).unwrap();
        let failed: Vec<&str> = checks
            .iter()
            .filter(|c| !c.holds)
            .map(|c| c.text.as_str())
            .collect();
        assert!(
            failed.is_empty(),
            "claims that do not hold:\n{}",
            failed.join("\n")
        );
        assert_eq!(
            checks.len(),
            paper().steps.iter().map(|s| s.claims.len()).sum::<usize>()
        );
    }

    #[test]
    fn every_claim_of_the_example_lesson_holds() {
        let checks = evaluate(&check_lesson(EXAMPLE).unwrap()).unwrap();
        assert!(checks.iter().all(|c| c.holds), "{checks:#?}");
    }

    /// The evaluation is not vacuous: each `less` or `greater` claim turned round fails on the
    /// same numbers, and the left side of each `within` claim is not within its factor of ten
    /// times the right side.
    #[test]
    fn the_opposite_of_every_claim_fails() {
        let original = paper();
        let mut turned = original.clone();
        for c in turned.steps.iter_mut().flat_map(|s| s.claims.iter_mut()) {
            c.is = match c.is {
                Comparison::Less => Comparison::Greater,
                Comparison::Greater => Comparison::Less,
                Comparison::Within => Comparison::Within,
            };
        }
        let checks = evaluate(&turned).unwrap();
        assert!(!checks.is_empty());
        for c in &checks {
            let claim = &original.steps[c.step - 1].claims[c.claim];
            if claim.is == Comparison::Within {
                let f = claim.factor.unwrap_or(1.0);
                assert!(
                    f < 10.0 && !(c.left >= 10.0 * c.right / f && c.left <= 10.0 * c.right * f),
                    "{}",
                    c.text
                );
            } else {
                assert!(!c.holds, "both a claim and its opposite hold: {}", c.text);
            }
        }
    }
}
