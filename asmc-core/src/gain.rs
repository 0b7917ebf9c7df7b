//! Gain-adaptation laws.

use crate::error::{ControlError, ParamError};
use crate::real::Real;
use crate::signals::norm;
use crate::state::StateSpace;
use crate::switching::Gain;
use crate::validate;
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// What a gain law sees at one evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainContext<T: Real, const N: usize> {
    /// Time.
    pub t: T,
    /// The sliding variable `sigma`.
    pub sigma: SVector<T, N>,
    /// The error the robust term acts on, `e = sigma - kappa` (`= sigma` without a reference).
    pub e: SVector<T, N>,
    /// `h = max(alpha0(x), 1)` (Sec. III.A).
    pub h: T,
    /// `||f||` with `f = [g, -drift]`, in the Frobenius norm (paper note 6).
    pub f_norm: T,
}

/// An adaptive (or state-dependent) gain with its own state.
pub trait GainLaw<T: Real, const N: usize> {
    /// The gain's state (an adaptive gain, a phase flag, or nothing).
    type State: StateSpace<T> + Copy + PartialEq;
    /// The state at the start of a run.
    fn initial_state(&self) -> Self::State;
    /// Discrete transitions taken at an evaluation before the gain is formed (a one-shot phase
    /// switch). The default takes none.
    #[inline]
    fn update(&self, ctx: &GainContext<T, N>, state: &Self::State) -> Self::State {
        let _ = ctx;
        *state
    }
    /// The gain. A barrier gain evaluated beyond its barrier returns
    /// [`ControlError::BarrierExceeded`].
    fn gain(
        &self,
        ctx: &GainContext<T, N>,
        state: &Self::State,
    ) -> Result<Gain<T, N>, ControlError>;
    /// The state's time derivative.
    fn state_derivative(&self, ctx: &GainContext<T, N>, state: &Self::State) -> Self::State;
    /// Checks that one forward-Euler step of length `dt` keeps the state admissible (a sampled
    /// controller advances its states that way). The default accepts every step.
    fn check_step(&self, dt: T) -> Result<(), ParamError> {
        let _ = dt;
        Ok(())
    }
}

/// The leakage (sigma-modification) adaptive gain of law (9):
/// `K = Kbar h ||f||`, `Kbar' = eta h ||sigma|| ||f|| - rho eta Kbar`, `Kbar(0) > 0`.
///
/// This is the single-term case of the state-dependent gains of \[30\]/\[3\]
/// (`theta_i' = eta_i ||s|| ||xi||^i - alpha_i eta_i theta_i` with `||xi|| <-> h ||f||`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LeakageGain<T: Real> {
    eta: T,
    rho: T,
    kbar0: T,
}

impl<T: Real> LeakageGain<T> {
    /// Validates `eta > 0`, `rho > 0`, `Kbar(0) > 0`.
    ///
    /// ```
    /// use asmc_core::LeakageGain;
    /// assert!(LeakageGain::new(0.025, 500.0, 0.01).is_ok());
    /// assert!(LeakageGain::new(0.025, 500.0, 0.0).is_err());
    /// ```
    pub fn new(eta: T, rho: T, kbar0: T) -> Result<Self, ParamError> {
        Ok(Self {
            eta: validate::positive("eta", eta)?,
            rho: validate::positive("rho", rho)?,
            kbar0: validate::positive("Kbar(0)", kbar0)?,
        })
    }
    /// Adaptation rate `eta`.
    pub fn eta(&self) -> T {
        self.eta
    }
    /// Leakage `rho`.
    pub fn rho(&self) -> T {
        self.rho
    }
    /// Initial gain `Kbar(0)`.
    pub fn kbar0(&self) -> T {
        self.kbar0
    }
}

impl<T: Real, const N: usize> GainLaw<T, N> for LeakageGain<T> {
    type State = T;
    fn initial_state(&self) -> T {
        self.kbar0
    }
    #[inline]
    fn gain(&self, ctx: &GainContext<T, N>, kbar: &T) -> Result<Gain<T, N>, ControlError> {
        Ok(Gain::Scalar(*kbar * ctx.h * ctx.f_norm))
    }
    #[inline]
    fn state_derivative(&self, ctx: &GainContext<T, N>, kbar: &T) -> T {
        self.eta * ctx.h * norm(&ctx.sigma) * ctx.f_norm - self.rho * self.eta * *kbar
    }
    /// One Euler step gives `Kbar+ = (1 - rho eta dt) Kbar + eta dt h ||sigma|| ||f||`, which
    /// keeps `Kbar > 0` (as (11) does in continuous time) only if `rho eta dt < 1`.
    fn check_step(&self, dt: T) -> Result<(), ParamError> {
        let r = self.rho * self.eta * dt;
        if r < T::one() {
            Ok(())
        } else {
            Err(ParamError::new(
                "fs",
                crate::real::to_f64(T::one() / dt),
                format!(
                    "> rho * eta = {} so that a forward-Euler step keeps Kbar > 0 (rho eta / fs < 1)",
                    crate::real::to_f64(self.rho * self.eta)
                ),
            ))
        }
    }
}
