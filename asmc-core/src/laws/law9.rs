//! Law (9) and, over the identity map, law (19): the leakage composition.

use crate::controller::{Controller, ControllerParams, LawRules};
use crate::error::ParamError;
use crate::gain::LeakageGain;
use crate::map::ConstraintMap;
use crate::model::Model;
use crate::real::{c, Real};
use crate::reference::ZeroReference;
use crate::surface::PiSurface;
use crate::switching::Saturation;
use crate::validate;
use nalgebra::{SMatrix, SVector};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Gains of the leakage law (9)/(19): `Omega`, `mu` (surface (7)), `Gamma`, `eta`, `rho`,
/// `eps` (saturation (10)) and `Kbar(0)`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct LeakageLawParams<T: Real, const N: usize> {
    /// Diagonal of `Omega > 0`.
    pub omega: SVector<T, N>,
    /// Surface exponent, `0 < mu <= 1`.
    pub mu: T,
    /// Linear feedback `Gamma`, symmetric positive definite.
    pub gamma: SMatrix<T, N, N>,
    /// Adaptation rate `eta > 0`.
    pub eta: T,
    /// Leakage `rho > 0`.
    pub rho: T,
    /// Boundary layer `eps > 0`.
    pub eps: T,
    /// Initial gain `Kbar(0) > 0`.
    pub kbar0: T,
}

impl<T: Real, const N: usize> LeakageLawParams<T, N> {
    /// The gains of the paper's experiment (Sec. V.C): `Omega = 0.2 I`, `Gamma = 0.0005 I`,
    /// `eta = 0.025`, `rho = 500`, `eps = 0.1`, `Kbar(0) = 0.01`, `mu = 1`.
    ///
    /// ```
    /// let p = asmc_core::LeakageLawParams::<f64, 2>::paper();
    /// assert_eq!(p.rho, 500.0);
    /// ```
    pub fn paper() -> Self {
        Self {
            omega: SVector::repeat(c(0.2)),
            mu: T::one(),
            gamma: SMatrix::identity() * c::<T>(0.0005),
            eta: c(0.025),
            rho: c(500.0),
            eps: c(0.1),
            kbar0: c(0.01),
        }
    }
    /// The same with another `mu`.
    pub fn with_mu(mut self, mu: T) -> Self {
        self.mu = mu;
        self
    }
}

/// Law (9) (with a logistic box) or (19) (with the identity map): one type, the map a
/// parameter. The only name of this composition's type.
pub type LeakageLaw<T, const N: usize, Mo, Ma> = Controller<
    Mo,
    Ma,
    PiSurface<T, N>,
    ZeroReference,
    LeakageGain<T>,
    Saturation<T>,
    ControllerParams<T, N>,
>;

/// Composes the leakage law: PI surface (7) + leakage gain + saturation (10) + `Gamma`, over
/// the given map. Every gain is validated; `Gamma` must be positive definite and `beta_lo`
/// positive, and stay so: the controller keeps these rules through `with_params` and
/// `with_model` ([`Controller::law_rules`]).
///
/// `v = -Gamma sigma - Kbar h ||f|| sat(sigma/eps) - Omega [chi]^mu`,
/// `u = beta_lo^{-1} Phi^{-1} Lambda Psi_zeta v` (law (9)).
///
/// Law (19) is this law over the identity map (`Lambda Psi_zeta = I`, `chi = x`, `||f|| =
/// sqrt(n + ||Omega [x]^mu||^2)`): `leakage_law(model, IdentityMap, &params)`, or
/// `law9.with_map(IdentityMap)`; there is no separate function for it.
pub fn leakage_law<T: Real, const N: usize, Mo: Model<T, N>, Ma: ConstraintMap<T, N>>(
    model: Mo,
    map: Ma,
    p: &LeakageLawParams<T, N>,
) -> Result<LeakageLaw<T, N, Mo, Ma>, ParamError> {
    validate::spd("Gamma", &p.gamma)?;
    validate::positive("beta_lo", model.beta_lo())?;
    Controller::builder(model, map)
        .surface(PiSurface::new(p.omega, p.mu)?)
        .gain(LeakageGain::new(p.eta, p.rho, p.kbar0)?)
        .switching(Saturation::new(p.eps)?)
        .params(ControllerParams::new().with_gamma(p.gamma))
        .build()?
        .with_law_rules(LawRules::LEAKAGE)
}
