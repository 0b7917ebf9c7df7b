//! Cases (a plant, a box, an initial state, gains and a horizon, all parameters) and the
//! paper's laws verified on them through the public API.

use crate::certificate::{Certificate, Theorem1, Theorem2};
use crate::check::{check_trajectory, CheckConfig, CheckError, TrajectoryReport};
use crate::plant::{BoxParams, KnownModel, PlantParams};
use asmc_constraints::{IdentityMap, LogisticBox};
use asmc_core::{
    barrier_law, leakage_law, BarrierLaw, BarrierLawParams, LeakageLaw, LeakageLawParams,
};
use asmc_core::{FeedbackController, ParamError};
use nalgebra::SVector;
use serde::{Deserialize, Serialize};
use std::ops::RangeInclusive;

/// One verification case. Serializable: a report carries its case, and [`Case`] is all that
/// is needed to replay it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case<const N: usize, G> {
    /// The constraint box.
    pub bx: BoxParams<N>,
    /// The initial state as signed fractions of the box ([`BoxParams::point`]).
    pub s0: SVector<f64, N>,
    /// The plant.
    pub plant: PlantParams<N>,
    /// The controller's gains.
    pub gains: G,
    /// Horizon.
    pub t_end: f64,
}

impl<const N: usize, G> Case<N, G> {
    /// `x(0)`.
    pub fn x0(&self) -> SVector<f64, N> {
        self.bx.point(&self.s0)
    }
}

/// The ranges cases are drawn from.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseSpace {
    /// `|delta1_k|`, `delta2_k`.
    pub half_width: RangeInclusive<f64>,
    /// Largest `|s_k|` of the initial state's fractions.
    pub max_fraction: f64,
    /// `alpha_bar`.
    pub alpha_bar: RangeInclusive<f64>,
    /// Largest `alpha0_gain` (`alpha0(x) = alpha0_gain ||x||`).
    pub alpha0_gain_max: f64,
    /// `beta_lo`.
    pub beta_lo: RangeInclusive<f64>,
    /// `beta_hi / beta_lo`.
    pub beta_ratio: RangeInclusive<f64>,
    /// Largest condition number of `Phi`.
    pub max_cond: f64,
    /// Horizon.
    pub t_end: f64,
}

impl CaseSpace {
    /// Boxes of half-width 0.2-1, initial states up to 90 % of the way to a wall, `alpha_bar`
    /// 0.05-0.6, `alpha0` up to `3 ||x||`, `beta_lo` 0.3-1 with `beta_hi/beta_lo` up to 3,
    /// `cond(Phi) <= 4`, 20 s.
    pub fn standard() -> Self {
        Self {
            half_width: 0.2..=1.0,
            max_fraction: 0.9,
            alpha_bar: 0.05..=0.6,
            alpha0_gain_max: 3.0,
            beta_lo: 0.3..=1.0,
            beta_ratio: 1.0..=3.0,
            max_cond: 4.0,
            t_end: 20.0,
        }
    }
    /// Every range's lower end satisfies the assumption it stands for (half-width,
    /// `alpha_bar`, `beta_lo` `> 0`; `beta_hi/beta_lo >= 1`; `0 <= max_fraction < 1`;
    /// `alpha0_gain_max >= 0`; `max_cond >= 1`; `t_end > 0`), so shrinking keeps every
    /// assumption true. The strategies ([`crate::strategy::cases`]) panic with this error.
    pub fn validate(&self) -> Result<(), ParamError> {
        use crate::strategy::{check_range, RangeRule};
        check_range("half_width", &self.half_width, RangeRule::Positive)?;
        check_range("alpha_bar", &self.alpha_bar, RangeRule::Positive)?;
        check_range("beta_lo", &self.beta_lo, RangeRule::Positive)?;
        check_range("beta_ratio", &self.beta_ratio, RangeRule::AtLeastOne)?;
        let scalar = |name: &str, v: f64, ok: bool, rule: &str| {
            if ok && v.is_finite() {
                Ok(())
            } else {
                Err(ParamError::new(name, v, rule))
            }
        };
        scalar(
            "max_fraction",
            self.max_fraction,
            (0.0..1.0).contains(&self.max_fraction),
            "in [0, 1)",
        )?;
        scalar(
            "alpha0_gain_max",
            self.alpha0_gain_max,
            self.alpha0_gain_max >= 0.0,
            ">= 0",
        )?;
        scalar("max_cond", self.max_cond, self.max_cond >= 1.0, ">= 1")?;
        scalar("t_end", self.t_end, self.t_end > 0.0, "> 0")
    }
}

/// A case's verdict: the case (to replay), the law and what the trajectory showed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report<const N: usize, G> {
    /// The law's name.
    pub law: String,
    /// The case.
    pub case: Case<N, G>,
    /// The claims.
    pub trajectory: TrajectoryReport,
}

impl<const N: usize, G> Report<N, G> {
    /// Whether the verdict is held ([`TrajectoryReport::holds`]: no claim violated, none
    /// evaluated fewer times than its coverage demands, no forced integrator step).
    pub fn holds(&self) -> bool {
        self.trajectory.holds()
    }
}

/// Law (9) for a case: the leakage law over the case's logistic box.
pub fn law9<const N: usize>(
    c: &Case<N, LeakageLawParams<f64, N>>,
) -> Result<LeakageLaw<f64, N, KnownModel<N>, LogisticBox<f64, N>>, ParamError> {
    let bx = LogisticBox::new(c.bx.delta1, c.bx.delta2)?;
    leakage_law(c.plant.model(), bx, &c.gains)
}

/// Law (19) for a case: the same gains over the identity map (the box is ignored by the law).
pub fn law19<const N: usize>(
    c: &Case<N, LeakageLawParams<f64, N>>,
) -> Result<LeakageLaw<f64, N, KnownModel<N>, IdentityMap>, ParamError> {
    leakage_law(c.plant.model(), IdentityMap, &c.gains)
}

/// Law (21) for a case, over the case's logistic box.
pub fn law21<const N: usize>(
    c: &Case<N, BarrierLawParams<f64, N>>,
) -> Result<BarrierLaw<f64, N, KnownModel<N>, LogisticBox<f64, N>>, ParamError> {
    let bx = LogisticBox::new(c.bx.delta1, c.bx.delta2)?;
    barrier_law(c.plant.model(), bx, &c.gains)
}

fn config<const N: usize, G>(c: &Case<N, G>, base: &CheckConfig<f64, N>) -> CheckConfig<f64, N> {
    let mut cfg = *base;
    cfg.t_end = c.t_end;
    cfg.constraint = Some(c.bx);
    cfg
}

/// Checks `cert` for `law` on the case's plant from its `x(0)`, over its horizon and box, and
/// files the result under the law's name: the common tail of every `verify_law*`.
fn report<const N: usize, G, C, K>(
    c: &Case<N, G>,
    base: &CheckConfig<f64, N>,
    name: &str,
    law: &C,
    cert: &K,
) -> Result<Report<N, G>, CheckError>
where
    G: Clone,
    C: FeedbackController<f64, N>,
    K: Certificate<N, State = C::State>,
{
    let plant = c.plant.plant();
    let tr = check_trajectory(&plant, law, cert, plant.state(c.x0()), &config(c, base))?;
    Ok(Report {
        law: name.into(),
        case: c.clone(),
        trajectory: tr,
    })
}

/// Verifies Theorem 1's claims (and invariance of the box) for law (9) on a case.
pub fn verify_law9<const N: usize>(
    c: &Case<N, LeakageLawParams<f64, N>>,
    base: &CheckConfig<f64, N>,
) -> Result<Report<N, LeakageLawParams<f64, N>>, CheckError> {
    let law = law9(c)?;
    let cert = Theorem1::new(&law, &c.plant.assumptions())?;
    report(c, base, "(9)", &law, &cert)
}

/// Verifies Theorem 1's claims for law (19) (with `alpha* = alpha_bar`) and invariance of the
/// case's box, which law (19) does not claim.
pub fn verify_law19<const N: usize>(
    c: &Case<N, LeakageLawParams<f64, N>>,
    base: &CheckConfig<f64, N>,
) -> Result<Report<N, LeakageLawParams<f64, N>>, CheckError> {
    let law = law19(c)?;
    let cert = Theorem1::new(&law, &c.plant.assumptions())?;
    report(c, base, "(19)", &law, &cert)
}

/// Verifies Theorem 2's claims (and invariance of the box) for law (21) on a case.
pub fn verify_law21<const N: usize>(
    c: &Case<N, BarrierLawParams<f64, N>>,
    base: &CheckConfig<f64, N>,
) -> Result<Report<N, BarrierLawParams<f64, N>>, CheckError> {
    let law = law21(c)?;
    let cert = Theorem2::new(&law, &c.plant.assumptions())?;
    report(c, base, "(21)", &law, &cert)
}
