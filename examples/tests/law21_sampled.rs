//! Law (21) on the formation plant in the sampled (30 Hz, ZOH, forward-Euler) loop of the
//! experiment: what survives of Theorem 2. Measured, then asserted with the margin seen:
//! `||e|| < eps_t` at every sample, and `||sigma|| <= eps_t + iota/(1+iota) ||sigma(0)||`
//! (reading 2's form of (27)) for `t >= Tc`.

use asmc_core::{BarrierPolicy, PForm};
use asmc_examples::designs::run_design;
use asmc_examples::{Design, GainOverrides, RunSpec};
use asmc_plants::formation::{ActuatorMode, Scenario};

fn norm(v: [f64; 2]) -> f64 {
    v[0].hypot(v[1])
}

/// Over the five noise seeds of Table 1, both scenarios, every actuator model and both `mu`;
/// the README's "peak `||e||` 0.61-0.90" is pinned as the range of the peaks over all runs.
#[test]
fn theorem2_bounds_hold_at_the_samples_of_the_30hz_loop() {
    let (eps_t, iota, tc) = (1.0, 0.1, 10.0);
    let (mut lowest_peak, mut highest_peak) = (f64::INFINITY, 0.0f64);
    for scenario in [Scenario::Constant, Scenario::Varying] {
        for actuator in [ActuatorMode::Lag, ActuatorMode::Gain, ActuatorMode::LagBeta] {
            for (mu, seed) in [1.0, 0.75]
                .into_iter()
                .flat_map(|mu| (1..=5).map(move |s| (mu, s)))
            {
                let d = Design::Law21 {
                    mu,
                    p_form: PForm::ThetaDot,
                    policy: BarrierPolicy::Reject,
                };
                let r = run_design::<f64>(
                    &d,
                    &GainOverrides::default(),
                    &RunSpec::paper(scenario, actuator, seed),
                )
                .unwrap();
                assert!(
                    r.held(),
                    "{scenario:?} {actuator:?} mu={mu} seed={seed}: {}",
                    r.stop_detail
                );
                let s0 = norm(r.trace[0].sigma);
                let max_e = r.trace.iter().map(|s| norm(s.e)).fold(0.0, f64::max);
                let bound = eps_t + iota / (1.0 + iota) * s0;
                let max_sigma_after = r
                    .trace
                    .iter()
                    .filter(|s| s.t >= tc)
                    .map(|s| norm(s.sigma))
                    .fold(0.0, f64::max);
                println!(
                    "{scenario:?} {:>8} mu={mu} seed={seed}: max||e|| = {max_e:.4} (< {eps_t}), max||sigma|| after Tc = {max_sigma_after:.4} <= {bound:.4}",
                    actuator.name()
                );
                assert!(max_e < eps_t, "||e|| reached {max_e}");
                lowest_peak = lowest_peak.min(max_e);
                highest_peak = highest_peak.max(max_e);
                assert!(
                    max_sigma_after <= bound,
                    "||sigma|| = {max_sigma_after} > {bound}"
                );
            }
        }
    }
    println!("peak ||e|| over all runs: {lowest_peak:.3}-{highest_peak:.3}");
    assert!(
        lowest_peak > 0.60 && highest_peak < 0.91,
        "peak ||e|| {lowest_peak}-{highest_peak}, the README states 0.61-0.90"
    );
}

#[test]
fn printed_generator_form_drives_kappa_to_zero_instead() {
    // With the printed p = theta/(1 - theta + iota), p -> 1/iota after Tc (reading 1): kappa
    // decays to 0 rather than settling at iota/(1+iota) sigma(0). Both forms must hold the
    // formation here; what differs is kappa(t) after Tc.
    let spec = RunSpec::paper(Scenario::Constant, ActuatorMode::Lag, 1);
    let run = |p_form| {
        run_design::<f64>(
            &Design::Law21 {
                mu: 1.0,
                p_form,
                policy: BarrierPolicy::Reject,
            },
            &GainOverrides::default(),
            &spec,
        )
        .unwrap()
    };
    let (a, b) = (run(PForm::ThetaDot), run(PForm::Printed));
    assert!(a.held() && b.held());
    let kappa = |r: &asmc_examples::RunResult, t: f64| {
        let s = r.trace.iter().find(|s| s.t >= t).unwrap();
        norm([s.sigma[0] - s.e[0], s.sigma[1] - s.e[1]])
    };
    let s0 = norm(a.trace[0].sigma);
    let expected = 0.1 / 1.1 * s0;
    // theta-dot form: kappa(t >= Tc) = iota/(1+iota) sigma(0), to forward-Euler accuracy.
    assert!(
        (kappa(&a, 30.0) - expected).abs() < 0.02 * expected,
        "{} vs {expected}",
        kappa(&a, 30.0)
    );
    // printed form: kappa(30 s) = kappa(Tc) e^{-(30 - Tc)/iota}, i.e. zero.
    assert!(kappa(&b, 30.0) < 1e-6 * s0, "{}", kappa(&b, 30.0));
}
