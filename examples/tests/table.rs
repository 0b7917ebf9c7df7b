//! The Table 1 runner gives the same results whatever the number of jobs.

use asmc_examples::table::run_table;
use asmc_examples::Design;
use asmc_plants::formation::{ActuatorMode, Scenario};

#[test]
fn json_is_identical_for_one_and_two_jobs() {
    let designs = Design::all();
    let scenarios = [Scenario::Constant, Scenario::Varying];
    let seeds = [1, 2];
    let one = serde_json::to_string(&run_table(
        &designs,
        &scenarios,
        &seeds,
        ActuatorMode::Lag,
        1,
    ))
    .unwrap();
    let two = serde_json::to_string(&run_table(
        &designs,
        &scenarios,
        &seeds,
        ActuatorMode::Lag,
        2,
    ))
    .unwrap();
    let three = serde_json::to_string(&run_table(
        &designs,
        &scenarios,
        &seeds,
        ActuatorMode::Lag,
        3,
    ))
    .unwrap();
    assert_eq!(one, two);
    assert_eq!(one, three);
    // The compared table is not a degenerate one (all lost, or empty): every row is there with
    // both seeds, and the paper's laws (9) and (21) held every run with metrics.
    let rows = run_table(&designs, &scenarios, &seeds, ActuatorMode::Lag, 1);
    assert_eq!(rows.len(), designs.len() * scenarios.len());
    assert_eq!(serde_json::to_string(&rows).unwrap(), one);
    let paper_laws: Vec<_> = rows
        .iter()
        .filter(|r| r.design.starts_with("(9)") || r.design.starts_with("(21)"))
        .collect();
    assert_eq!(paper_laws.len(), 8, "(9) and (21) at two mu, two scenarios");
    for r in paper_laws {
        assert_eq!(r.runs.len(), seeds.len());
        for run in &r.runs {
            assert!(
                run.held(),
                "{} {}: {}",
                r.design,
                r.scenario,
                run.stop_detail
            );
            let m = run.metrics.as_ref().expect("metrics of a held run");
            assert!(
                m.rmse_mm > 0.0 && m.rmse_mm < 10.0,
                "{} {}: {m:?}",
                r.design,
                r.scenario
            );
        }
    }
}

#[test]
fn rows_come_in_design_then_scenario_order_with_every_seed() {
    let rows = run_table(
        &[Design::Law9 { mu: 1.0 }],
        &[Scenario::Varying, Scenario::Constant],
        &[3, 4, 5],
        ActuatorMode::Gain,
        2,
    );
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0].scenario, "varying");
    assert_eq!(rows[1].scenario, "constant");
    let seeds: Vec<u64> = rows[0].runs.iter().map(|r| r.spec.seed).collect();
    assert_eq!(seeds, vec![3, 4, 5]);
}
