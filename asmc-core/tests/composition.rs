//! Composition from the public API only: the typed builder, and a user's gain law (a
//! sigma-modification) with its own typed error, written without copying any library body.
use asmc_constraints::{IdentityMap, LogisticBox};
use asmc_core::{
    barrier_law, leakage_law, BarrierLawParams, ControlError, Controller, ControllerParams,
    FeedbackController, FnModel, Gain, GainContext, GainLaw, InputScaling, LeakageGain,
    LeakageLawParams, Model, PiSurface, Saturation,
};
use nalgebra::{Matrix2, Vector2};

fn model() -> impl Model<f64, 2> + Copy + std::fmt::Debug {
    FnModel::new(
        |x: &Vector2<f64>| Matrix2::new(1.0, 0.3 + 0.5 * x[0], -0.2, 0.8),
        |x: &Vector2<f64>| x.norm(),
        0.5,
    )
    .unwrap()
}

fn boxed() -> LogisticBox<f64, 2> {
    LogisticBox::new(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11)).unwrap()
}

/// The classic sigma-modification: `K = Kbar h ||f||`, `Kbar' = gamma h ||sigma|| ||f|| -
/// sigma_m Kbar`, refusing to form a gain when one Euler step of the adaptation would move
/// `Kbar` by more than `max_jump` (a condition of its own, which needs `dt`).
#[derive(Debug, Clone, Copy)]
struct SigmaModification {
    gamma: f64,
    sigma_m: f64,
    kbar0: f64,
    max_jump: f64,
}

/// The law's own error.
#[derive(Debug, Clone, Copy, PartialEq)]
enum SigmaModError {
    JumpTooLarge { t: f64, jump: f64, max_jump: f64 },
}

impl From<SigmaModError> for ControlError {
    fn from(e: SigmaModError) -> Self {
        match e {
            SigmaModError::JumpTooLarge { t, jump, max_jump } => ControlError::GainLaw {
                t,
                law: "sigma-modification",
                condition: "one Euler step of Kbar is too large",
                value: jump,
                limit: max_jump,
            },
        }
    }
}

impl SigmaModification {
    fn rate(&self, ctx: &GainContext<f64, 2>, kbar: f64) -> f64 {
        self.gamma * ctx.h * ctx.sigma.norm() * ctx.f_norm - self.sigma_m * kbar
    }
}

impl GainLaw<f64, 2> for SigmaModification {
    type State = f64;
    type Error = SigmaModError;
    fn initial_state(&self) -> f64 {
        self.kbar0
    }
    fn gain(&self, ctx: &GainContext<f64, 2>, kbar: &f64) -> Result<Gain<f64, 2>, SigmaModError> {
        // The context carries what the law needs: x, chi, the step dt (0 in continuous time).
        assert!(ctx.x.iter().all(|v| v.is_finite()) && ctx.chi.iter().all(|v| v.is_finite()));
        let jump = (self.rate(ctx, *kbar) * ctx.dt).abs();
        if jump > self.max_jump {
            return Err(SigmaModError::JumpTooLarge {
                t: ctx.t,
                jump,
                max_jump: self.max_jump,
            });
        }
        Ok(Gain::Scalar(*kbar * ctx.h * ctx.f_norm))
    }
    fn state_derivative(&self, ctx: &GainContext<f64, 2>, kbar: &f64) -> f64 {
        self.rate(ctx, *kbar)
    }
}

#[test]
fn builder_equals_the_law_function() {
    let p = LeakageLawParams::<f64, 2>::paper();
    let law9 = leakage_law(model(), boxed(), &p).unwrap();
    let built = Controller::builder(model(), boxed())
        .surface(PiSurface::new(p.omega, p.mu).unwrap())
        .gain(LeakageGain::new(p.eta, p.rho, p.kbar0).unwrap())
        .switching(Saturation::new(p.eps).unwrap())
        .gamma(p.gamma)
        .build()
        .unwrap();
    let x = Vector2::new(0.1, -0.05);
    let s = law9.initial_state(0.0, &x).unwrap();
    assert_eq!(built.initial_state(0.0, &x).unwrap(), s);
    assert_eq!(
        built.step(0.0, &x, &s, 1.0 / 30.0).unwrap(),
        law9.step(0.0, &x, &s, 1.0 / 30.0).unwrap()
    );
    // Law (19) is the same composition over the identity map.
    let law19 = leakage_law(model(), IdentityMap, &p).unwrap();
    let swapped = law9.with_map(IdentityMap);
    let s19 = law19.initial_state(0.0, &x).unwrap();
    assert_eq!(swapped.initial_state(0.0, &x).unwrap(), s19);
    assert_eq!(
        swapped.step(0.0, &x, &s19, 1.0 / 30.0).unwrap(),
        law19.step(0.0, &x, &s19, 1.0 / 30.0).unwrap()
    );
}

#[test]
fn builder_checks_the_composition() {
    let b = Controller::builder(model(), boxed())
        .surface(PiSurface::new(Vector2::repeat(0.2), 1.0).unwrap())
        .gain(LeakageGain::new(0.025, 500.0, 0.01).unwrap())
        .switching(Saturation::new(0.1).unwrap());
    let e = b.gamma(-Matrix2::identity()).build().unwrap_err();
    assert_eq!(e.name(), "Gamma");
    let mut params = asmc_core::ControllerParams::new();
    params.rcond_min = 2.0;
    assert_eq!(b.params(params).build().unwrap_err().name(), "rcond_min");
    assert!(b.build().is_ok());
}

#[test]
fn a_user_gain_law_composes_and_reports_its_own_error() {
    let p = LeakageLawParams::<f64, 2>::paper();
    let mine = SigmaModification {
        gamma: 0.025,
        sigma_m: 12.5,
        kbar0: 0.01,
        max_jump: 1e-3,
    };
    let law = leakage_law(model(), boxed(), &p).unwrap().with_gain(mine);
    let x = Vector2::new(0.1, -0.05);
    let s = law.initial_state(0.0, &x).unwrap();
    // Continuous time (dt = 0): no step, no jump.
    let ev = law.evaluate(0.0, &x, &s).unwrap();
    assert_eq!(ev.state.gain, 0.01);
    // A small step passes; the jump grows with dt until the law's own condition refuses it.
    assert!(law.step(0.0, &x, &s, 1e-3).is_ok());
    let err = law.step(0.0, &x, &s, 10.0).unwrap_err();
    match err {
        ControlError::GainLaw {
            t,
            law,
            value,
            limit,
            ..
        } => {
            assert_eq!((t, law, limit), (0.0, "sigma-modification", 1e-3));
            assert!(value > limit);
        }
        other => panic!("expected the law's own error, got {other:?}"),
    }
    assert!(err.to_string().contains("sigma-modification"));
}

/// A model without an input bound (`beta_lo = 0`).
#[derive(Debug, Clone, Copy)]
struct NoInputBound;

impl Model<f64, 2> for NoInputBound {
    fn regressor(&self, _x: &Vector2<f64>) -> Matrix2<f64> {
        Matrix2::identity()
    }
    fn alpha0(&self, _x: &Vector2<f64>) -> f64 {
        0.0
    }
    fn beta_lo(&self) -> f64 {
        0.0
    }
}

/// Law (9)'s own rules (`Gamma` positive definite, `beta_lo > 0`) survive every swap: new
/// parameters or a new model are checked against them, also after another part was swapped;
/// the same parts from the builder carry no such rule.
#[test]
fn a_laws_rules_survive_the_swaps() {
    let p = LeakageLawParams::<f64, 2>::paper();
    let law9 = leakage_law(model(), boxed(), &p).unwrap();
    assert!(law9.law_rules().gamma_definite() && law9.law_rules().beta_lo_positive());
    // Gamma = 0 is semi-definite (Controller::new accepts it) but not law (9)'s Gamma.
    let zero = ControllerParams::new();
    assert_eq!(law9.with_params(zero).unwrap_err().name(), "Gamma");
    let singular = zero.with_gamma(Matrix2::new(1.0, 0.0, 0.0, 0.0));
    assert_eq!(law9.with_params(singular).unwrap_err().name(), "Gamma");
    assert_eq!(
        law9.with_map(IdentityMap)
            .with_switching(Saturation::new(0.2).unwrap())
            .with_params(zero)
            .unwrap_err()
            .name(),
        "Gamma"
    );
    // beta_lo > 0 stays required even without the beta_lo normalisation.
    let unit = law9
        .with_params(law9.params().with_scaling(InputScaling::Unit))
        .unwrap();
    assert_eq!(unit.with_model(NoInputBound).unwrap_err().name(), "beta_lo");
    // A positive definite Gamma is accepted, and the rules stay.
    let faster = law9
        .with_params(zero.with_gamma(Matrix2::identity() * 0.01))
        .unwrap();
    assert_eq!(faster.params().gamma, Matrix2::identity() * 0.01);
    assert_eq!(faster.law_rules(), law9.law_rules());
    // The builder imposes only Controller::new's rules: Gamma = 0 and beta_lo = 0 (unit
    // scaling) are a valid composition there.
    let built = Controller::builder(model(), boxed())
        .surface(*law9.surface())
        .gain(*law9.gain())
        .switching(*law9.switching())
        .build()
        .unwrap();
    assert!(!built.law_rules().gamma_definite());
    assert!(built
        .with_params(zero.with_scaling(InputScaling::Unit))
        .unwrap()
        .with_model(NoInputBound)
        .is_ok());
    // Law (21) keeps beta_lo > 0 whatever the scaling.
    let law21 = barrier_law(model(), boxed(), &BarrierLawParams::paper()).unwrap();
    assert!(!law21.law_rules().gamma_definite() && law21.law_rules().beta_lo_positive());
    let law21_unit = law21
        .with_params(ControllerParams::new().with_scaling(InputScaling::Unit))
        .unwrap();
    assert_eq!(
        law21_unit.with_model(NoInputBound).unwrap_err().name(),
        "beta_lo"
    );
}

/// `.gamma()` and `.params()` commute: the `Gamma` given by `.gamma()` is built in either order.
#[test]
fn builder_gamma_and_params_commute() {
    let b = Controller::builder(model(), boxed())
        .surface(PiSurface::new(Vector2::repeat(0.2), 1.0).unwrap())
        .gain(LeakageGain::new(0.025, 500.0, 0.01).unwrap())
        .switching(Saturation::new(0.1).unwrap());
    let gamma = Matrix2::identity() * 0.0005;
    let params = ControllerParams::new()
        .with_gamma(Matrix2::identity() * 3.0)
        .with_scaling(InputScaling::Unit);
    let first = b.gamma(gamma).params(params).build().unwrap();
    let last = b.params(params).gamma(gamma).build().unwrap();
    assert_eq!(first.params(), last.params());
    assert_eq!(first.params().gamma, gamma);
    assert_eq!(first.params().scaling, InputScaling::Unit);
    // Without .gamma(), the parameters' own Gamma is built.
    assert_eq!(
        b.params(params).build().unwrap().params().gamma,
        Matrix2::identity() * 3.0
    );
    // A user's test builds a gain context through its constructor.
    let ctx = GainContext::new(0.0, Vector2::zeros()).with_e(Vector2::new(0.3, 0.4));
    assert_eq!((ctx.e, ctx.h, ctx.dt), (Vector2::new(0.3, 0.4), 1.0, 0.0));
}
