//! Whether a leader phase admits a steady formation.
//!
//! At exact tracking (`r_ij = r_d`), (29) gives `y_ij' = 0 => w_j = b_i sin(theta_ij) / x_d` and
//! `x_ij' = 0 => b_j = b_i cos(theta_ij) + y_d w_j`, so
//! `theta_ij' = w_i - (b_i / x_d) sin(theta_ij)`. For a constant leader velocity a steady state
//! (`theta_ij' = 0`) exists only if `|w_i x_d / b_i| <= 1`: the leader's turning radius
//! `b_i / |w_i|` must be at least `x_d`. Otherwise exact tracking forces `theta_ij` to rotate
//! for ever (period `2 pi / sqrt(w_i^2 - (b_i/x_d)^2)`) with `b_j` changing sign.

use super::params::LeaderProfile;
use asmc_core::real::to_f64;
use asmc_core::Real;
use serde::{Deserialize, Serialize};

/// The kind of steady state a phase admits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SteadyState {
    /// `|ratio| < 1`: two equilibria of `theta_ij`, one stable.
    Exists,
    /// `|ratio| = 1` (to rounding): one non-hyperbolic equilibrium `theta_ij = +-pi/2`,
    /// approached only algebraically.
    Marginal,
    /// `|ratio| > 1`: no equilibrium; `theta_ij` rotates at exact tracking.
    Absent,
}

/// The feasibility of one leader phase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhaseFeasibility {
    /// Start of the phase (s).
    pub t_start: f64,
    /// Leader linear velocity `b_i` (m/s).
    pub b_i: f64,
    /// Leader angular velocity `w_i` (rad/s).
    pub w_i: f64,
    /// `w_i x_d / b_i`.
    pub ratio: f64,
    /// Whether a steady formation exists.
    pub steady_state: SteadyState,
    /// At a steady state: `theta_ij = asin(ratio)` (the stable equilibrium, `|theta_ij| <= pi/2`).
    pub theta_ij: Option<f64>,
    /// At a steady state: the follower's velocity `(b_j, w_j)`.
    pub follower_velocity: Option<(f64, f64)>,
    /// Without one: the period of `theta_ij`'s rotation at exact tracking (s).
    pub rotation_period: Option<f64>,
}

/// The feasibility of every phase of a leader profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Feasibility {
    /// `x_d` (m).
    pub x_d: f64,
    /// One entry per phase, in time order.
    pub phases: Vec<PhaseFeasibility>,
}

impl Feasibility {
    /// Whether every phase admits a steady state (marginal counts).
    pub fn steady_state_exists(&self) -> bool {
        self.phases
            .iter()
            .all(|p| p.steady_state != SteadyState::Absent)
    }
}

/// `w_i x_d / b_i`; `0` for a stationary leader, infinite for turning on the spot.
pub fn steady_state_ratio<T: Real>(b_i: T, w_i: T, x_d: T) -> T {
    if b_i == T::zero() {
        if w_i == T::zero() {
            T::zero()
        } else {
            T::one() / T::zero()
        }
    } else {
        w_i * x_d / b_i
    }
}

/// The steady-state feasibility of one phase `(b_i, w_i)` for `r_d = (x_d, y_d)`.
///
/// ```
/// use asmc_plants::formation::{phase_feasibility, SteadyState};
/// let x_d = 0.25 / 0.17;
/// let p = phase_feasibility(0.0, 0.1, 0.07, x_d, -0.016 * x_d);
/// assert!((p.ratio - 1.0294).abs() < 1e-4);
/// assert_eq!(p.steady_state, SteadyState::Absent);
/// ```
pub fn phase_feasibility<T: Real>(t_start: T, b_i: T, w_i: T, x_d: T, y_d: T) -> PhaseFeasibility {
    let ratio = steady_state_ratio(b_i, w_i, x_d);
    let r = to_f64(ratio);
    let tol = 16.0 * to_f64(T::default_epsilon());
    let steady_state = if !r.is_finite() || r.abs() > 1.0 + tol {
        SteadyState::Absent
    } else if r.abs() >= 1.0 - tol {
        SteadyState::Marginal
    } else {
        SteadyState::Exists
    };
    let (b, w, xd, yd) = (to_f64(b_i), to_f64(w_i), to_f64(x_d), to_f64(y_d));
    let (theta_ij, follower_velocity, rotation_period) = match steady_state {
        SteadyState::Absent => {
            let a = b / xd;
            let disc = w * w - a * a;
            let period = if disc > 0.0 {
                2.0 * core::f64::consts::PI / disc.sqrt()
            } else {
                f64::INFINITY
            };
            (None, None, Some(period))
        }
        _ => {
            let th = r.clamp(-1.0, 1.0).asin();
            let w_j = w; // theta_ij' = 0
            let b_j = b * th.cos() + yd * w_j;
            (Some(th), Some((b_j, w_j)), None)
        }
    };
    PhaseFeasibility {
        t_start: to_f64(t_start),
        b_i: b,
        w_i: w,
        ratio: r,
        steady_state,
        theta_ij,
        follower_velocity,
        rotation_period,
    }
}

/// The steady-state feasibility of every phase of `leader` for `r_d = (x_d, y_d)`.
///
/// ```
/// use asmc_plants::{feasibility, Scenario};
/// let x_d = 0.25 / 0.17;
/// let f = feasibility(&Scenario::Constant.leader::<f64>(), x_d, -0.016 * x_d);
/// assert!(!f.steady_state_exists());
/// ```
pub fn feasibility<T: Real>(leader: &LeaderProfile<T>, x_d: T, y_d: T) -> Feasibility {
    Feasibility {
        x_d: to_f64(x_d),
        phases: leader
            .phases()
            .into_iter()
            .map(|(t0, b, w)| phase_feasibility(t0, b, w, x_d, y_d))
            .collect(),
    }
}
