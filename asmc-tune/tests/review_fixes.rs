//! The review's findings on the tuning, pinned: a result that still breaks a constraint is
//! `infeasible`, never `tuned` (however much the search lowered its cost); a NaN margin is a
//! counterexample, never a certificate; the types read from JSON are checked as their
//! constructors check them.

use asmc_tune::{
    certify, thread_pool, tune, Attack, Certification, Counterexample, Dimension, Evaluator,
    GainBound, GainSpace, Neighbourhood, ObjectiveSpec, RunMeasure, SeedSplit, Status, TuneConfig,
    Verdict,
};
use proptest::prelude::*;

/// Every point keeps its box margin below the required 0.05 (infeasible everywhere), less so
/// the nearer the gains are to `target`: the search lowers the cost without reaching
/// feasibility.
struct NeverFeasible {
    target: Vec<f64>,
}

impl Evaluator for NeverFeasible {
    type Case = u64;
    fn evaluate(&self, gains: &[(String, f64)], _seed: &u64) -> RunMeasure {
        let d: f64 = gains
            .iter()
            .zip(&self.target)
            .map(|((_, g), t)| (g.ln() - t.ln()).powi(2))
            .sum();
        RunMeasure {
            rmse_mm: Some(10.0 + d),
            effort_b: Some(0.5),
            effort_w: Some(0.5),
            feature_kept: true,
            box_margin: 0.04 / (1.0 + d),
            max_command: [0.1, 0.1],
            preflight_passed: true,
            refused: None,
        }
    }
}

fn space() -> GainSpace {
    GainSpace::new(vec![
        GainBound::around("a", 1.0, 10.0).unwrap(),
        GainBound::around("b", 0.5, 10.0).unwrap(),
    ])
    .unwrap()
}

#[test]
fn a_less_infeasible_result_is_infeasible_not_tuned() {
    let spec = ObjectiveSpec::new(1.0, 0.05, [0.3, 0.6]).unwrap();
    let pool = thread_pool(1).unwrap();
    let out = tune(
        &space(),
        &NeverFeasible {
            target: vec![3.0, 0.2],
        },
        &[1, 2],
        &spec,
        &TuneConfig::new(40).unwrap(),
        &pool,
        &|| (),
    )
    .unwrap();
    assert!(!out.start.feasible, "the start must be infeasible");
    assert!(out.improved && out.best.cost < out.start.cost);
    assert!(!out.best.feasible);
    // No certification record at all: the certification cannot rescue it either.
    let status = Status::of(&out, &[]);
    assert_eq!(status, Status::Infeasible);
    assert!(!status.writes_gains());
    assert!(out.best.violations.iter().any(|v| v.contains("box margin")));
}

/// Margin `0.9 - x`, but NaN on `x` in `[nan_from, nan_to]`.
struct NanPatch {
    nan_from: f64,
    nan_to: f64,
}

impl Attack for NanPatch {
    fn verdict(&mut self, p: &[(String, f64)]) -> Verdict {
        let x = p[0].1;
        let margin = if (self.nan_from..=self.nan_to).contains(&x) {
            f64::NAN
        } else {
            1.5 - x
        };
        Verdict {
            margin,
            violated: (margin < 0.0).then(|| "past the wall".into()),
        }
    }
}

#[test]
fn a_nan_margin_at_the_nominal_point_is_a_counterexample() {
    let n = Neighbourhood::new(vec![Dimension::new("x", 0.0, 1.0, 0.5).unwrap()]).unwrap();
    let found = certify(
        &n,
        &mut NanPatch {
            nan_from: 0.0,
            nan_to: 1.0,
        },
        50,
        1,
    )
    .unwrap();
    match found {
        Certification::NotCertified {
            evaluations,
            counterexample,
        } => {
            assert_eq!((evaluations, counterexample.evaluation), (1, 1));
            assert!(counterexample.margin.is_nan());
            assert!(counterexample.violated.contains("NaN"));
        }
        other => panic!("a NaN case was certified: {other:?}"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]
    /// Wherever a NaN patch lies that the search meets, the result is never a certificate with a
    /// NaN margin: either the patch is reported as the counterexample, or (patch missed) the
    /// worst margin is a number.
    #[test]
    fn no_certificate_carries_a_nan(from in 0.0f64..0.9, width in 0.05f64..0.5, seed in 0u64..100) {
        let n = Neighbourhood::new(vec![Dimension::new("x", 0.0, 1.0, 0.5).unwrap()]).unwrap();
        let mut attack = NanPatch { nan_from: from, nan_to: from + width };
        match certify(&n, &mut attack, 60, seed).unwrap() {
            Certification::Certified { worst_margin, .. } => prop_assert!(!worst_margin.is_nan()),
            Certification::NotCertified { counterexample, .. } => {
                prop_assert!(counterexample.margin.is_nan());
                let x = counterexample.params[0].1;
                prop_assert!((from..=from + width).contains(&x));
            }
        }
    }
}

#[test]
fn a_nan_counterexample_survives_json() {
    let ce = Counterexample {
        params: vec![("x".into(), 0.5)],
        margin: f64::NAN,
        violated: "the margin is not a number (NaN)".into(),
        evaluation: 1,
    };
    let json = serde_json::to_string(&ce).unwrap();
    let back: Counterexample = serde_json::from_str(&json).unwrap();
    assert!(back.margin.is_nan());
    assert_eq!(back.violated, ce.violated);
}

/// Each JSON text is refused, with the rule's parameter named in the error.
#[test]
fn json_is_checked_as_the_constructors_check() {
    fn refused<T: serde::de::DeserializeOwned + std::fmt::Debug>(json: &str, names: &str) {
        let e = serde_json::from_str::<T>(json).expect_err(json);
        assert!(e.to_string().contains(names), "{json}: {e}");
    }
    refused::<SeedSplit>(r#"{"tuning":[1,2],"validation":[2,3]}"#, "validation seeds");
    refused::<SeedSplit>(r#"{"tuning":[],"validation":[2]}"#, "tuning seeds");
    refused::<SeedSplit>(r#"{"tuning":[1,1],"validation":[2]}"#, "tuning seeds");
    refused::<GainBound>(
        r#"{"name":"rho","paper":1.0,"lo":2.0,"hi":3.0}"#,
        "rho bounds",
    );
    refused::<GainBound>(r#"{"name":"rho","paper":-1.0,"lo":-2.0,"hi":3.0}"#, "rho");
    refused::<GainSpace>(r#"{"bounds":[]}"#, "gains");
    refused::<GainSpace>(
        r#"{"bounds":[{"name":"rho","paper":1.0,"lo":2.0,"hi":3.0}]}"#,
        "rho bounds",
    );
    let spec = |penalty: &str, margin: &str| {
        format!(
            r#"{{"effort_weight":1.0,"box_margin":0.05,"command_bound":[0.3,0.6],"command_margin":{margin},"penalty":{penalty}}}"#
        )
    };
    refused::<ObjectiveSpec>(&spec("0.0", "0.0"), "penalty");
    refused::<ObjectiveSpec>(&spec("-1e6", "0.0"), "penalty");
    refused::<ObjectiveSpec>(&spec("1e6", "1.0"), "command margin");
    refused::<ObjectiveSpec>(
        r#"{"effort_weight":1.0,"box_margin":0.5,"command_bound":[0.3,0.6],"penalty":1e6}"#,
        "box margin",
    );
    refused::<Dimension>(
        r#"{"name":"tau","lo":0.2,"hi":0.1,"nominal":0.15}"#,
        "tau range",
    );
    refused::<Dimension>(
        r#"{"name":"seed","lo":0.5,"hi":2.0,"nominal":1.0,"integer":true}"#,
        "seed range",
    );
    refused::<Neighbourhood>(r#"{"dims":[]}"#, "neighbourhood");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    /// What the constructors accept survives a JSON round trip unchanged (values on a grid of
    /// eighths, which serde_json's float parsing reads back exactly).
    #[test]
    fn checked_values_round_trip(
        weight in 0u32..80, margin in 0u32..4, b in 1u32..40, w in 1u32..40, cm in 0u32..8,
        penalty in 1u32..1000, paper in 1u32..800, factor in 2u32..50, n_tune in 1u64..5,
        n_val in 1u64..5,
    ) {
        let eighths = |k: u32| f64::from(k) / 8.0;
        let (weight, margin, b, w, cm) =
            (eighths(weight), eighths(margin), eighths(b), eighths(w), eighths(cm));
        let (penalty, paper, factor) = (f64::from(penalty) * 1e3, eighths(paper), f64::from(factor));
        let spec = ObjectiveSpec::new(weight, margin, [b, w]).unwrap()
            .with_command_margin(cm).unwrap().with_penalty(penalty).unwrap();
        let back: ObjectiveSpec = serde_json::from_str(&serde_json::to_string(&spec).unwrap()).unwrap();
        prop_assert_eq!(back, spec);
        let space = GainSpace::new(vec![GainBound::new("g", paper, paper / 2.0, paper * factor).unwrap()]).unwrap();
        let back: GainSpace = serde_json::from_str(&serde_json::to_string(&space).unwrap()).unwrap();
        prop_assert_eq!(back, space);
        let split = SeedSplit::new((1..=n_tune).collect(), (100..100 + n_val).collect()).unwrap();
        let back: SeedSplit = serde_json::from_str(&serde_json::to_string(&split).unwrap()).unwrap();
        prop_assert_eq!(back, split);
        let n = Neighbourhood::new(vec![
            Dimension::new("x", 0.0, paper, paper / 2.0).unwrap(),
            Dimension::new("seed", 1.0, 9.0, 1.0).unwrap().whole().unwrap(),
        ]).unwrap();
        let back: Neighbourhood = serde_json::from_str(&serde_json::to_string(&n).unwrap()).unwrap();
        prop_assert_eq!(back, n);
    }
}
