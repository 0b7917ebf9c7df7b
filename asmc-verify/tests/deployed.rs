//! Verification of what a user deploys, on plants the library does not know:
//!
//! - a user's plant defined here (a rigid body's angular velocity, 3 states) implements only
//!   `Plant` (with `output_rate`): no newtype, no trait of asmc-verify;
//! - a plant without `output_rate` is refused with a typed error, not given a default;
//! - law (9) in `f32`, sampled at 100 Hz with forward-Euler controller states (the deployed
//!   loop), certified by Theorem 1 at every sample and the box between samples;
//! - Theorem 1 and Theorem 2 over a user's own map (a tanh box meeting the map contract);
//! - a trajectory with forced integrator steps is inconclusive, never held.
// `!(a < b)` is deliberate: a NaN must be refused.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
mod common;

use asmc_constraints::LogisticBox;
use asmc_core::sim::Integrator;
use asmc_core::{
    barrier_law, leakage_law, BarrierLawParams, ConstraintMap, ControlError, ControllerState,
    FnModel, LeakageLawParams, OutputLost, OutputRateError, Plant, Real,
};
use asmc_verify::case::{law9, Case};
use asmc_verify::certificate::{
    Certificate, ClaimSink, ClaimSpec, FlowPoint, PaperClaim, PerturbationScale, Theorem1, Theorem2,
};
use asmc_verify::check::{check_trajectory, CheckConfig, CheckError, Verdict};
use asmc_verify::plant::{Assumptions, BoxParams};
use asmc_verify::sampled::{check_sampled, sampled_band, SampledCheckConfig};
use nalgebra::{Matrix3, SVector, Vector3};

/// A rigid body's angular velocity `w` under torques: `J w' = -(w x J w) + d(t) + beta(t) u`,
/// so `w' = alpha(w, t) + beta(t) J^{-1} u` with `alpha = J^{-1}(-(w x J w) + d(t))`, the form
/// (1) with `Phi = J^{-1}`. The state is `(w, latched u)`.
#[derive(Debug, Clone, Copy)]
struct RigidBody<T: Real> {
    inertia: Vector3<T>,
    disturbance: T,
}

impl<T: Real> RigidBody<T> {
    fn beta(&self, t: T) -> T {
        asmc_core::real::c::<T>(0.8)
            + asmc_core::real::c::<T>(0.2) * (t * asmc_core::real::c(0.7)).sin()
    }
    fn alpha(&self, w: &Vector3<T>, t: T) -> Vector3<T> {
        let jw = w.component_mul(&self.inertia);
        let d =
            Vector3::new(t.sin(), (t * asmc_core::real::c(1.3)).cos(), T::one()) * self.disturbance;
        (-w.cross(&jw) + d).component_div(&self.inertia)
    }
    fn rate(&self, t: T, s: &(Vector3<T>, Vector3<T>)) -> Vector3<T> {
        self.alpha(&s.0, t) + s.1.component_div(&self.inertia) * self.beta(t)
    }
}

impl<T: Real> Plant<T, 3> for RigidBody<T> {
    type State = (Vector3<T>, Vector3<T>);
    fn derivative(&self, t: T, s: &Self::State) -> Self::State {
        (self.rate(t, s), Vector3::zeros())
    }
    fn apply_command(&self, _t: T, s: &Self::State, u: &Vector3<T>) -> Self::State {
        (s.0, *u)
    }
    fn output(&self, _t: T, s: &Self::State) -> Result<Vector3<T>, OutputLost> {
        Ok(s.0)
    }
    fn output_rate(&self, t: T, s: &Self::State) -> Result<Vector3<T>, OutputRateError> {
        Ok(self.rate(t, s))
    }
}

/// The same body, as a user who did not implement `output_rate`.
#[derive(Debug, Clone, Copy)]
struct NoRate(RigidBody<f64>);

impl Plant<f64, 3> for NoRate {
    type State = (Vector3<f64>, Vector3<f64>);
    fn derivative(&self, t: f64, s: &Self::State) -> Self::State {
        self.0.derivative(t, s)
    }
    fn apply_command(&self, t: f64, s: &Self::State, u: &Vector3<f64>) -> Self::State {
        self.0.apply_command(t, s, u)
    }
    fn output(&self, t: f64, s: &Self::State) -> Result<Vector3<f64>, OutputLost> {
        self.0.output(t, s)
    }
}

const HALF_WIDTH: f64 = 0.5;

fn body<T: Real>() -> RigidBody<T> {
    RigidBody {
        inertia: Vector3::new(0.8, 1.0, 1.4).map(asmc_core::real::c::<T>),
        disturbance: asmc_core::real::c(0.05),
    }
}

/// Assumption 1 for the body on the box `|w_k| < 0.5` with `alpha0 = 1` (`h = 1`):
/// `||alpha|| <= (||w x J w|| + ||d||)/J_min <= (J_max ||w||^2 + sqrt(3) d)/J_min`, and
/// `beta in [0.6, 1]`.
fn assumptions() -> Assumptions {
    let w2 = 3.0 * HALF_WIDTH * HALF_WIDTH;
    Assumptions {
        alpha_bar: (1.4 * w2 + 3f64.sqrt() * 0.05) / 0.8,
        beta_lo: 0.6,
        beta_hi: 1.0,
    }
}

fn bx() -> BoxParams<3> {
    BoxParams {
        delta1: Vector3::repeat(-HALF_WIDTH),
        delta2: Vector3::repeat(HALF_WIDTH),
    }
}

fn gains<T: Real>() -> LeakageLawParams<T, 3> {
    let c = asmc_core::real::c::<T>;
    LeakageLawParams {
        omega: Vector3::repeat(c(0.5)),
        mu: T::one(),
        gamma: Matrix3::identity() * c(2.0),
        eta: c(0.2),
        rho: c(2.0),
        eps: c(0.1),
        kbar0: c(0.5),
    }
}

/// Law (9) for the body in the scalar `T`: `Phi = J^{-1}`, `alpha0 = 1`, `beta_lo = 0.6`,
/// the logistic box on `|w_k| < 0.5`.
macro_rules! law9_for {
    ($t:ty) => {{
        let inv: Matrix3<$t> = Matrix3::from_diagonal(&body::<$t>().inertia.map(|j| 1.0 / j));
        let model = FnModel::new(move |_w: &Vector3<$t>| inv, |_w: &Vector3<$t>| 1.0, 0.6).unwrap();
        let h = HALF_WIDTH as $t;
        let boxed = LogisticBox::new(Vector3::repeat(-h), Vector3::repeat(h)).unwrap();
        leakage_law(model, boxed, &gains::<$t>()).unwrap()
    }};
}

const STARTS: [[f64; 3]; 5] = [
    [0.3, -0.2, 0.1],
    [-0.4, 0.35, -0.3],
    [0.0, 0.0, 0.45],
    [0.42, 0.42, -0.42],
    [-0.1, -0.45, 0.2],
];

/// The claims of Theorem 1 that are pointwise in the closed loop's state, so they hold at
/// every sample of a sampled loop as in continuous time; with invariance and the horizon.
const POINTWISE: [&str; 5] = [
    "T1.17.outside_layer",
    "T1.17.layer_exact",
    "T1.17.layer_quarter",
    "invariance",
    "horizon",
];

/// The deployed controller: law (9) in f32 at 100 Hz, forward-Euler states, on the user's
/// plant in f32, 20 s from 5 initial states: the verdict is held (every claim of Theorem 1
/// and the generic ones); the pointwise claims and the box at every sample (2001), the box
/// also at every integrator step between samples (8 per hold), the horizon completes.
#[test]
fn an_f32_law9_at_100_hz_on_a_user_plant_is_certified() {
    let law = law9_for!(f32);
    let plant = body::<f32>();
    let cert = Theorem1::new(&law, &assumptions()).unwrap();
    let cfg = SampledCheckConfig::<f32, 3>::new(20.0, 100.0).with_constraint(bx());
    for w0 in STARTS {
        let x0 = Vector3::from(w0).map(|v| v as f32);
        let r = check_sampled(&plant, &law, &cert, (x0, Vector3::zeros()), &cfg).unwrap();
        println!(
            "w0 = {w0:?}: {}, {} samples, sup||u|| = {:.3}",
            r.verdict(),
            r.points,
            r.u_sup
        );
        for c in &r.claims {
            println!(
                "  {:<26} {:?} margin {:+.3e}",
                c.name, c.outcome, c.worst_margin
            );
        }
        assert_eq!(r.stop, "completed", "{}", r.stop_detail);
        assert_eq!(r.points, 2001);
        assert_eq!(r.forced_steps, 0);
        // Certified: every claim of Theorem 1 (printed and corrected) and the generic ones.
        assert_eq!(r.strict(), Ok(()), "w0 = {w0:?}");
        for name in POINTWISE {
            let c = r.claim(name).unwrap();
            assert!(c.holds(), "w0 = {w0:?}: {name}: {c:?}");
        }
        // At every sample, not only covered.
        for name in ["T1.17.layer_exact", "invariance"] {
            assert_eq!(r.claim(name).unwrap().evaluations(), r.points, "{name}");
        }
        // The band of the same loop, for any plant and scalar.
        let b = sampled_band(
            &plant,
            &law,
            &bx(),
            (x0, Vector3::zeros()),
            100.0,
            20.0,
            10.0,
        )
        .unwrap();
        assert!(b.completed && b.min_box_margin > 0.0, "{b:?}");
    }
}

/// The same f32 law and plant in continuous time (the controller evaluated inside the
/// integrator, Dopri5 at f32-attainable tolerances): every claim held too.
#[test]
fn an_f32_law9_in_continuous_time_is_certified() {
    let law = law9_for!(f32);
    let plant = body::<f32>();
    let cert = Theorem1::new(&law, &assumptions()).unwrap();
    let cfg = CheckConfig::<f32, 3>::new(20.0, 0.02).with_constraint(bx());
    let x0 = Vector3::from(STARTS[1]).map(|v| v as f32);
    let r = check_trajectory(&plant, &law, &cert, (x0, Vector3::zeros()), &cfg).unwrap();
    println!(
        "f32 continuous: {}, {} points, forced {}",
        r.verdict(),
        r.points,
        r.forced_steps
    );
    assert_eq!(r.strict(), Ok(()));
    assert_eq!(r.points, 1001);
}

/// The same gains at 10 Hz: too slow a rate for them (the "first plausible gains"
/// case), and the loop leaves the box *between* two samples; the run stops at the integrator
/// step of the exit, not at the next sample, and invariance fails there.
#[test]
fn an_exit_between_samples_fails_invariance() {
    let law = law9_for!(f32);
    let plant = body::<f32>();
    let cert = Theorem1::new(&law, &assumptions()).unwrap();
    let mut cfg = SampledCheckConfig::<f32, 3>::new(2.0, 10.0).with_constraint(bx());
    cfg.integrator = Integrator::Rk4 { max_step: 1e-3 };
    let x0 = Vector3::new(0.0f32, 0.0, 0.45);
    let r = check_sampled(&plant, &law, &cert, (x0, Vector3::zeros()), &cfg).unwrap();
    println!("{}: {}", r.verdict(), r.stop_detail);
    assert_eq!(r.stop, "constraint_violated", "{}", r.stop_detail);
    let inv = r.claim("invariance").unwrap();
    assert!(inv.outcome.is_violated(), "{inv:?}");
    // The exit is located onto the wall (event location): margin 0, a strict violation.
    assert!(inv.worst_margin <= 0.0, "{inv:?}");
    assert!(inv.worst_x.iter().any(|v| v.abs() >= HALF_WIDTH), "{inv:?}");
    // Between samples: the exit time is not a sample instant (samples are 0.1 s apart).
    let k = (inv.worst_t * 10.0).round();
    assert!(
        (inv.worst_t - k / 10.0).abs() > 1e-3,
        "exit at {}",
        inv.worst_t
    );
    assert!(matches!(r.verdict(), Verdict::Failed { .. }));
    assert!(r.strict().is_err());
}

/// A plant without `output_rate` is refused with the typed error, at the first point.
#[test]
fn a_plant_without_output_rate_is_refused() {
    let law = law9_for!(f64);
    let cert = Theorem1::new(&law, &assumptions()).unwrap();
    let p = NoRate(body());
    let s0 = (Vector3::new(0.1, 0.0, 0.0), Vector3::zeros());
    let e = check_trajectory(&p, &law, &cert, s0, &CheckConfig::new(1.0, 0.05)).unwrap_err();
    assert_eq!(
        e,
        CheckError::OutputRate {
            t: 0.0,
            source: OutputRateError::NotProvided
        }
    );
    let e = check_sampled(&p, &law, &cert, s0, &SampledCheckConfig::new(1.0, 100.0)).unwrap_err();
    assert!(matches!(e, CheckError::OutputRate { .. }), "{e}");
    // The same body with the rate passes in continuous time, f64.
    let r = check_trajectory(
        &body::<f64>(),
        &law,
        &cert,
        s0,
        &CheckConfig::new(5.0, 0.05).with_constraint(bx()),
    )
    .unwrap();
    println!("with the rate: {}", r.verdict());
    assert_eq!(r.strict(), Ok(()));
}

/// A user's box map by `x = r tanh(zeta)` (the map contract with `J g = r`, scale `1/min r`).
#[derive(Debug, Clone, Copy)]
struct TanhBox<const N: usize> {
    r: SVector<f64, N>,
}

impl<const N: usize> ConstraintMap<f64, N> for TanhBox<N> {
    fn to_unconstrained(
        &self,
        x: &SVector<f64, N>,
        t: f64,
    ) -> Result<SVector<f64, N>, ControlError> {
        let mut z = SVector::zeros();
        for k in 0..N {
            let s = x[k] / self.r[k];
            if !(s.abs() < 1.0) {
                return Err(ControlError::OutsideConstraint {
                    t,
                    component: k,
                    value: x[k],
                    lower: -self.r[k],
                    upper: self.r[k],
                });
            }
            z[k] = s.atanh();
        }
        Ok(z)
    }
    fn to_constrained(&self, zeta: &SVector<f64, N>, _t: f64) -> SVector<f64, N> {
        zeta.zip_map(&self.r, |z, r| r * z.tanh())
    }
    fn jacobian(&self, zeta: &SVector<f64, N>, _t: f64) -> SVector<f64, N> {
        zeta.zip_map(&self.r, |z, r| r * (1.0 - z.tanh().powi(2)))
    }
    fn uncertainty_gain(&self, zeta: &SVector<f64, N>, _t: f64) -> SVector<f64, N> {
        zeta.map(|z| 1.0 / (1.0 - z.tanh().powi(2)))
    }
    fn origin(&self, _t: f64) -> SVector<f64, N> {
        SVector::zeros()
    }
    fn bounds(&self, _t: f64) -> Option<(SVector<f64, N>, SVector<f64, N>)> {
        Some((-self.r, self.r))
    }
}

impl<const N: usize> PerturbationScale for TanhBox<N> {
    fn perturbation_scale(&self) -> f64 {
        1.0 / self.r.min()
    }
}

/// Theorems 1 and 2 over the user's map, on the stored base cases (a symmetric tanh box
/// inside each case's box): the claims that hold for the stock laws hold for these
/// compositions too, and the map passes its conformance test.
#[test]
fn theorems_1_and_2_certify_compositions_over_a_user_map() {
    let c9: Case<2, LeakageLawParams<f64, 2>> = common::stored("law9_standard_0");
    let r = c9.bx.delta1.abs().zip_map(&c9.bx.delta2, f64::min);
    let map = TanhBox { r };
    asmc_verify::conformance::check_map(
        &map,
        &asmc_verify::conformance::ConformanceConfig::for_scalar::<f64>(),
    )
    .unwrap();
    let law = leakage_law(c9.plant.model(), map, &c9.gains).unwrap();
    let cert = Theorem1::new(&law, &c9.plant.assumptions()).unwrap();
    let plant = c9.plant.plant();
    let tanh_box = BoxParams {
        delta1: -r,
        delta2: r,
    };
    let x0 = tanh_box.point(&c9.s0);
    let cfg = CheckConfig::new(c9.t_end, 0.02).with_constraint(tanh_box);
    let rep = check_trajectory(&plant, &law, &cert, plant.state(x0), &cfg).unwrap();
    println!("(9) over tanh: {} ({} points)", rep.verdict(), rep.points);
    for name in [
        "T1.17.outside_layer",
        "T1.17.layer_exact",
        "T1.17.layer_quarter",
        "T1.envelope.a_posteriori",
        "invariance",
        "horizon",
    ] {
        assert!(
            rep.claim(name).unwrap().holds(),
            "{name}: {:?}",
            rep.claim(name)
        );
    }
    // The stock law (9) on the same case, for comparison: the same claims hold.
    let stock = law9(&c9).unwrap();
    let rs = check_trajectory(
        &plant,
        &stock,
        &Theorem1::new(&stock, &c9.plant.assumptions()).unwrap(),
        plant.state(c9.x0()),
        &CheckConfig::new(c9.t_end, 0.02).with_constraint(c9.bx),
    )
    .unwrap();
    assert!(rs.claim("T1.17.layer_exact").unwrap().holds());

    let c21: Case<2, BarrierLawParams<f64, 2>> = common::stored("law21_standard_0");
    let r = c21.bx.delta1.abs().zip_map(&c21.bx.delta2, f64::min);
    let map = TanhBox { r };
    let law = barrier_law(c21.plant.model(), map, &c21.gains).unwrap();
    let cert = Theorem2::new(&law, &c21.plant.assumptions()).unwrap();
    let plant = c21.plant.plant();
    let tanh_box = BoxParams {
        delta1: -r,
        delta2: r,
    };
    let cfg = CheckConfig::new(c21.t_end, 0.02).with_constraint(tanh_box);
    let rep = check_trajectory(
        &plant,
        &law,
        &cert,
        plant.state(tanh_box.point(&c21.s0)),
        &cfg,
    )
    .unwrap();
    println!("(21) over tanh: {} ({} points)", rep.verdict(), rep.points);
    for c in [
        PaperClaim::T2Barrier,
        PaperClaim::T2ProofBound,
        PaperClaim::T2_27Reading2,
    ] {
        assert!(
            rep.claim(c.name()).unwrap().holds(),
            "{}: {:?}",
            c.name(),
            rep.claim(c.name())
        );
    }
    assert!(rep.claim("invariance").unwrap().holds() && rep.claim("horizon").unwrap().holds());
}

/// A drift that jumps at `t = 0.5013` (between records), on the user's body: at tolerances
/// below what the jump allows at Dopri5's smallest step (`1e-12` of the record interval: the
/// error of a step across the jump is about `h 0.4 |e_i|`, above the smallest admissible
/// tolerances, `rtol = 100 eps`, `atol = 1e-20`, for every admissible `h`), the integrator
/// forces steps, and the
/// trajectory is inconclusive (never held; the strict check fails with the count); at the
/// default tolerances the same run has no forced step.
#[derive(Debug, Clone, Copy)]
struct Jump(RigidBody<f64>);

impl Plant<f64, 3> for Jump {
    type State = (Vector3<f64>, Vector3<f64>);
    fn derivative(&self, t: f64, s: &Self::State) -> Self::State {
        let (d, u) = self.0.derivative(t, s);
        let jump = if t < 0.5013 { 0.2 } else { -0.2 };
        (d + Vector3::repeat(jump), u)
    }
    fn apply_command(&self, t: f64, s: &Self::State, u: &Vector3<f64>) -> Self::State {
        self.0.apply_command(t, s, u)
    }
    fn output(&self, t: f64, s: &Self::State) -> Result<Vector3<f64>, OutputLost> {
        self.0.output(t, s)
    }
    fn output_rate(&self, t: f64, s: &Self::State) -> Result<Vector3<f64>, OutputRateError> {
        Ok(self.derivative(t, s).0)
    }
}

#[test]
fn forced_steps_make_a_trajectory_inconclusive() {
    let law = law9_for!(f64);
    let cert = Theorem1::new(&law, &assumptions()).unwrap();
    let p = Jump(body());
    let s0 = (Vector3::new(0.1, -0.1, 0.2), Vector3::zeros());
    let base = CheckConfig::new(2.0, 0.05).with_constraint(bx());
    let ok = check_trajectory(&p, &law, &cert, s0, &base).unwrap();
    println!(
        "default tolerances: {}, forced {}",
        ok.verdict(),
        ok.forced_steps
    );
    assert_eq!(ok.forced_steps, 0);
    assert!(!matches!(ok.verdict(), Verdict::Inconclusive { .. }));
    let tight = base.with_integrator(Integrator::Dopri5 {
        rtol: 100.0 * f64::EPSILON,
        atol: 1e-20,
        max_step: 0.05,
    });
    let r = check_trajectory(&p, &law, &cert, s0, &tight).unwrap();
    println!(
        "tight tolerances: {}, forced {}",
        r.verdict(),
        r.forced_steps
    );
    assert!(r.forced_steps > 0);
    assert!(!r.holds());
    assert!(
        matches!(r.verdict(), Verdict::Inconclusive { forced_steps, .. } if forced_steps == r.forced_steps)
    );
    assert_eq!(r.strict(), Err(r.verdict()));
    // Every claim may still be recorded as held: the verdict is not, and the JSON says why.
    let json = serde_json::to_value(&r).unwrap();
    assert_eq!(json["forced_steps"], r.forced_steps);
}

/// Claims on time alone, violated from their deadline on: "early" before the jump's forced
/// step, "late" and "late_pointwise" after it (the last declared pointwise).
const TIMED: [(ClaimSpec, f64); 3] = [
    (ClaimSpec::new("early", "t <= 0.1"), 0.1),
    (ClaimSpec::new("late", "t <= 1.0"), 1.0),
    (
        ClaimSpec::new("late_pointwise", "t <= 1.0 (declared pointwise)").pointwise(),
        1.0,
    ),
];

/// A certificate checking the claims of `TIMED` it is given.
struct Timed {
    specs: Vec<ClaimSpec>,
    deadlines: Vec<f64>,
}

impl Timed {
    fn of(which: &[usize]) -> Self {
        Self {
            specs: which.iter().map(|&i| TIMED[i].0).collect(),
            deadlines: which.iter().map(|&i| TIMED[i].1).collect(),
        }
    }
}

impl Certificate<3> for Timed {
    type State = ControllerState<Vector3<f64>, (), f64>;
    type Memory = ();
    fn claims(&self) -> &[ClaimSpec] {
        &self.specs
    }
    fn lyapunov(&self, _: &FlowPoint<'_, 3, Self::State>) -> f64 {
        0.0
    }
    fn lyapunov_rate(&self, _: &FlowPoint<'_, 3, Self::State>) -> f64 {
        0.0
    }
    fn start(&self, _: &FlowPoint<'_, 3, Self::State>) {}
    fn check(&self, p: &FlowPoint<'_, 3, Self::State>, _: &mut (), sink: &mut ClaimSink) {
        for (i, d) in self.deadlines.iter().enumerate() {
            sink.check(i, p.t, *d);
        }
    }
}

/// On a trajectory with forced steps, a violation at or before the first forced step, or of a
/// pointwise claim, is still a counterexample (failed); one after it is inconclusive.
#[test]
fn counterexamples_before_the_forced_step_or_pointwise_stay_failed() {
    let law = law9_for!(f64);
    let p = Jump(body());
    let s0 = (Vector3::new(0.1, -0.1, 0.2), Vector3::zeros());
    let cfg = CheckConfig::new(2.0, 0.05)
        .with_constraint(bx())
        .with_integrator(Integrator::Dopri5 {
            rtol: 100.0 * f64::EPSILON,
            atol: 1e-20,
            max_step: 0.05,
        });
    let run = |which: &[usize]| check_trajectory(&p, &law, &Timed::of(which), s0, &cfg).unwrap();
    let r = run(&[1]);
    let at = r.first_forced_at.expect("a forced step");
    assert!(r.forced_steps > 0 && at > 0.1 && at < 1.0, "{at}");
    let late = r.claim("late").unwrap();
    assert!(late.first_violation_t.unwrap() > at);
    assert!(
        matches!(r.verdict(), Verdict::Inconclusive { .. }),
        "{}",
        r.verdict()
    );
    for which in [&[0, 1][..], &[2], &[0, 1, 2]] {
        let r = run(which);
        let expected: Vec<String> = which
            .iter()
            .filter(|&&i| i != 1)
            .map(|&i| TIMED[i].0.name.to_string())
            .collect();
        assert_eq!(
            r.verdict(),
            Verdict::Failed { claims: expected },
            "{which:?}"
        );
        assert!(r.strict().is_err());
    }
}
