//! PLASMC's optic-flow stage (issue 15, item 5) through the per-channel certificate
//! ([`PerChannelLeakage`]) over random admissible cases: the first-order plant
//! `xdot = a_k(x, t) + alpha(x, t) + beta Phi u` with `x = h - h_d`, `Phi = -I`,
//! `beta = 1/depth` (the depth unknown inside a stated range), a known drift `a_k` that the
//! controller cancels through the model ([`WithKnownDrift`]), a disturbance with
//! `|alpha_k| <= alpha_bar`, the channel funnel (log barrier), the PI surface with `mu = 1`,
//! the per-channel leakage gain, per-channel saturation and PLASMC's clamp policy, as PLASMC
//! composes it (`examples/src/landing/plasmc.rs`, `InputScaling::Unit`).
mod common;

use asmc_constraints::{BarrierForm, ChannelFunnel};
use asmc_core::{
    ConstraintPolicy, Controller, ControllerParams, FnModel, InputScaling, OutputLost,
    OutputRateError, PerChannelLeakageGain, PerChannelSaturation, PiSurface, Plant, WithKnownDrift,
};
use asmc_verify::certificate::{
    PerChannelAssumptions, PerChannelLeakage, PerturbationScale, PER_CHANNEL_CLAIMS,
};
use asmc_verify::check::{check_trajectory, CheckConfig, TrajectoryReport};
use asmc_verify::conformance::{check_map, ConformanceConfig};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use serde::{Deserialize, Serialize};

/// One admissible case of the optic-flow stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct FlowCase {
    /// The stated depth range `[depth_lo, depth_hi]`: `beta in [1/depth_hi, 1/depth_lo]`.
    depth_lo: f64,
    depth_hi: f64,
    /// The plant's depth (unknown to the controller).
    depth: f64,
    /// `|alpha_k| <= alpha_bar`: `alpha_k = alpha_bar a_k sin(w_k t + phi_k + x_k)`, `|a_k| <= 1`.
    alpha_bar: f64,
    alpha_amp: [f64; 3],
    alpha_freq: [f64; 3],
    alpha_phase: [f64; 3],
    /// The known drift `a_k(x, t) = A x + c cos(w t)` (rows of `A`).
    drift_a: [[f64; 3]; 3],
    drift_c: [f64; 3],
    drift_w: f64,
    /// The funnel `p_k(t)`.
    p0: [f64; 3],
    p_inf: [f64; 3],
    rate: [f64; 3],
    /// `x_k(0) = start_k p0_k`, `|start_k| < 1`.
    start: [f64; 3],
    /// Gains: `Gamma` (diagonal), `Omega`, `eta`, `rho`, `Kbar(0)`, `E`.
    gamma: [f64; 3],
    omega: [f64; 3],
    eta: [f64; 3],
    rho: [f64; 3],
    kappa0: [f64; 3],
    width: [f64; 3],
    t_end: f64,
}

fn v(a: [f64; 3]) -> Vector3<f64> {
    Vector3::from(a)
}

impl FlowCase {
    fn assumptions(&self) -> PerChannelAssumptions {
        PerChannelAssumptions {
            alpha_bar: self.alpha_bar,
            beta_lo: 1.0 / self.depth_hi,
            beta_hi: 1.0 / self.depth_lo,
        }
    }
    fn drift_matrix(&self) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| self.drift_a[i][j])
    }
    fn known_drift(&self) -> impl Fn(&Vector3<f64>, f64) -> Vector3<f64> + Copy {
        let (a, c, w) = (self.drift_matrix(), v(self.drift_c), self.drift_w);
        move |x: &Vector3<f64>, t: f64| a * x + c * (w * t).cos()
    }
    fn funnel(&self) -> ChannelFunnel<f64, 3> {
        ChannelFunnel::log_barrier(v(self.p0), v(self.p_inf), v(self.rate)).unwrap()
    }
    fn x0(&self) -> Vector3<f64> {
        v(self.start).component_mul(&v(self.p0))
    }
}

fn minus_identity(_x: &Vector3<f64>) -> Matrix3<f64> {
    -Matrix3::identity()
}

fn zero_alpha0(_x: &Vector3<f64>) -> f64 {
    0.0
}

/// The plant `xdot = a_k(x, t) + alpha(x, t) - u / depth`; state `(x, latched u)`.
struct FlowPlant<'a>(&'a FlowCase);

impl FlowPlant<'_> {
    fn rate(&self, t: f64, s: &(Vector3<f64>, Vector3<f64>)) -> Vector3<f64> {
        let c = self.0;
        let alpha = Vector3::from_fn(|k, _| {
            c.alpha_bar * c.alpha_amp[k] * (c.alpha_freq[k] * t + c.alpha_phase[k] + s.0[k]).sin()
        });
        c.known_drift()(&s.0, t) + alpha - s.1 / c.depth
    }
}

impl Plant<f64, 3> for FlowPlant<'_> {
    type State = (Vector3<f64>, Vector3<f64>);
    fn derivative(&self, t: f64, s: &Self::State) -> Self::State {
        (self.rate(t, s), Vector3::zeros())
    }
    fn apply_command(&self, _t: f64, s: &Self::State, u: &Vector3<f64>) -> Self::State {
        (s.0, *u)
    }
    fn output(&self, _t: f64, s: &Self::State) -> Result<Vector3<f64>, OutputLost> {
        Ok(s.0)
    }
    fn output_rate(&self, t: f64, s: &Self::State) -> Result<Vector3<f64>, OutputRateError> {
        Ok(self.rate(t, s))
    }
}

/// Runs the case's closed loop through the certificate.
fn run(c: &FlowCase) -> TrajectoryReport {
    let base = FnModel::new(
        minus_identity as fn(&Vector3<f64>) -> Matrix3<f64>,
        zero_alpha0 as fn(&Vector3<f64>) -> f64,
        1.0,
    )
    .unwrap();
    let model = WithKnownDrift::new(base, c.known_drift());
    let law = Controller::builder(model, c.funnel())
        .surface(PiSurface::new(v(c.omega), 1.0).unwrap())
        .gain(PerChannelLeakageGain::new(v(c.eta), v(c.rho), v(c.kappa0)).unwrap())
        .switching(PerChannelSaturation::new(v(c.width)).unwrap())
        .params(
            ControllerParams::new()
                .with_gamma(Matrix3::from_diagonal(&v(c.gamma)))
                .with_scaling(InputScaling::Unit)
                .with_constraint_policy(ConstraintPolicy::Clamp { margin: 1e-6 }),
        )
        .build()
        .unwrap();
    let cert = PerChannelLeakage::new(&law, &c.assumptions()).unwrap();
    let cfg = CheckConfig::new(c.t_end, 0.01);
    check_trajectory(&FlowPlant(c), &law, &cert, (c.x0(), Vector3::zeros()), &cfg).unwrap()
}

/// Every claim of the certificate holds (not violated, covered as its spec demands), and the
/// run reached its horizon; the unconditional claims were evaluated at every point.
fn assert_holds(c: &FlowCase, r: &TrajectoryReport) -> Result<(), TestCaseError> {
    for spec in PER_CHANNEL_CLAIMS.iter().map(|s| s.name).chain(["horizon"]) {
        let cl = r.claim(spec).unwrap();
        prop_assert!(
            cl.holds(),
            "{spec} fails ({:?}) on {c:?}: margin {:.3e} at t = {:.3}, x = {:?} (lhs {:.3e}, rhs {:.3e})",
            cl.outcome,
            cl.worst_margin,
            cl.worst_t,
            cl.worst_x,
            cl.worst_lhs,
            cl.worst_rhs
        );
    }
    for spec in [
        "PC.invariance",
        "PC.gain_positive",
        "PC.Vdot.layer_exact",
        "PC.gain.a_posteriori",
    ] {
        prop_assert_eq!(
            r.claim(spec).unwrap().evaluations(),
            3 * r.points,
            "{}",
            spec
        );
    }
    Ok(())
}

/// PLASMC's own stage (the lab's gains and flow funnel, `E = (1.5, 1.5, 0.5)`) and stored
/// random cases (`tests/data/plasmc_flow.json`, drawn once from [`cases`]): every claim holds.
#[test]
fn stored_cases_hold() {
    let stored: Vec<FlowCase> = common::stored("plasmc_flow");
    assert!(stored.len() >= 2);
    for c in &stored {
        let r = run(c);
        assert_holds(c, &r).unwrap();
        assert_eq!(r.stop, "completed");
    }
}

/// The channel funnel's perturbation scale `1/(2 min p)` meets the map contract (rule 6) in
/// both barrier forms and is what the conformance test measures.
#[test]
fn channel_funnel_scale_passes_conformance_in_both_forms() {
    let (p0, p_inf, rate) = (
        Vector3::new(2.0, 1.0, 0.5),
        Vector3::new(0.3, 0.1, 0.2),
        Vector3::new(0.5, 1.0, 2.0),
    );
    let cfg = ConformanceConfig::for_scalar::<f64>();
    for form in [BarrierForm::Full, BarrierForm::Half] {
        let f = ChannelFunnel::new(p0, p_inf, rate, form).unwrap();
        assert!((f.perturbation_scale() - 1.0 / (2.0 * 0.1)).abs() < 1e-12);
        let seen = check_map(&f, &cfg).unwrap();
        assert!(seen.origin_constant);
        assert!(
            seen.scale_needed <= f.perturbation_scale() * (1.0 + 1e-9),
            "{form:?}: {}",
            seen.scale_needed
        );
    }
}

/// Random admissible cases: depth ranges and depths, disturbances with `|alpha_k| <=
/// alpha_bar`, known drifts, funnels, initial errors inside the funnel, gains.
fn cases() -> impl Strategy<Value = FlowCase> {
    let v3 = |lo: f64, hi: f64| prop::array::uniform3(lo..hi);
    (
        (0.5f64..6.0, 1.0f64..3.0, 0.0f64..1.0, 0.0f64..1.0),
        (v3(-1.0, 1.0), v3(0.0, 3.0), v3(0.0, 6.3)),
        (
            prop::array::uniform3(v3(-0.5, 0.5)),
            v3(-1.0, 1.0),
            0.0f64..2.0,
        ),
        (v3(1.0, 10.0), v3(0.05, 0.5), v3(0.1, 1.0), v3(-0.9, 0.9)),
        (
            v3(0.05, 1.0),
            v3(0.001, 0.1),
            v3(0.01, 1.0),
            v3(0.5, 5.0),
            v3(0.01, 1.0),
            v3(0.1, 2.0),
        ),
    )
        .prop_map(
            |(
                (d_lo, d_span, d_at, a_bar),
                (amp, freq, phase),
                (a, c, w),
                (p0, pf, rate, start),
                (gamma, omega, eta, rho, kappa0, width),
            )| {
                let d_hi = d_lo * d_span;
                FlowCase {
                    depth_lo: d_lo,
                    depth_hi: d_hi,
                    depth: d_lo + d_at * (d_hi - d_lo),
                    alpha_bar: a_bar,
                    alpha_amp: amp,
                    alpha_freq: freq,
                    alpha_phase: phase,
                    drift_a: a,
                    drift_c: c,
                    drift_w: w,
                    p0,
                    p_inf: [p0[0] * pf[0], p0[1] * pf[1], p0[2] * pf[2]],
                    rate,
                    start,
                    gamma,
                    omega,
                    eta,
                    rho,
                    kappa0,
                    width,
                    t_end: 10.0,
                }
            },
        )
}

proptest! {
    #![proptest_config(common::config(common::CENTRAL_CASES, "proptest-regressions/plasmc.txt"))]
    /// Over random admissible cases every claim of the per-channel certificate holds: the
    /// funnel is never left, the gains stay positive and within their a posteriori bound, the
    /// per-channel inequality holds outside the layer and with the layer term, and the
    /// envelope and ultimate bound on `sigma_k` hold.
    #[test]
    fn random_admissible_cases_hold(c in cases()) {
        let r = run(&c);
        assert_holds(&c, &r)?;
    }
}

/// Prints a drawn case as JSON (to extend the stored data): `cargo test -p asmc-verify --test
/// plasmc -- --ignored --nocapture print_a_case`.
#[test]
#[ignore]
fn print_a_case() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let c = cases().new_tree(&mut runner).unwrap().current();
    println!("{}", serde_json::to_string_pretty(&c).unwrap());
}

/// The claims can fail: on PLASMC's stored case with a disturbance 20 times `alpha_bar`
/// (`|alpha_k|` up to `2`, stated `0.1`) the a priori per-channel inequality
/// `PC.Vdot.outside_layer` is violated (24 of 1048 points, worst margin about `-3e2`), so its
/// passes above are not vacuous. Its coverage is real as well: the stored case starts outside
/// the layer (`|sigma_k(0)| >= E_k`), so the inequality and the ultimate bound are evaluated.
/// (A depth outside the stated range, `beta < beta_lo`, is not caught on this case: with
/// `Kbar_k < q*` the adaptation term `b_lo (Kbar_k - q*) Kbar_k'/eta_k` is negative enough to
/// keep the inequality; the claim is evidence for the stated ranges, not a test of them.)
#[test]
fn understated_disturbance_is_caught() {
    let stored: Vec<FlowCase> = common::stored("plasmc_flow");
    let lab = &stored[0];
    let r = run(lab);
    assert!(r.claim("PC.Vdot.outside_layer").unwrap().evaluations() > 0);
    assert!(r.claim("PC.ultimate.a_posteriori").unwrap().evaluations() > 0);
    let stronger = FlowCase {
        alpha_amp: [20.0, -20.0, 20.0],
        ..lab.clone()
    };
    let r = run(&stronger);
    let cl = r.claim("PC.Vdot.outside_layer").unwrap();
    assert!(cl.outcome.is_violated(), "{:?}", cl.outcome);
    assert!(cl.worst_margin < -1.0, "{}", cl.worst_margin);
}
