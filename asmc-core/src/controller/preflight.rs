//! The sampling pre-flight: does a sampled loop at `fs`, its controller states advanced by
//! forward Euler, keep the first steps admissible? A prediction from the gains, the model's
//! bounds and the rate, before any run.
//!
//! # The rule
//!
//! With `dt = 1/fs`, the plant bounds of Assumption 1 (`||alpha|| <= max(alpha0(x), 1)
//! alpha_bar`, `beta_lo <= beta <= beta_hi`) and the box `(lower, upper)` of the controller's
//! map, the pre-flight follows `steps` samples `k = 0, 1, ..` from `(t0, x0)`:
//!
//! 1. the controller's own step rule ([`FeedbackController::check_step`], e.g. law (9)'s
//!    `rho eta dt < 1`) must accept `dt`;
//! 2. the controller is stepped at `x_k` exactly as the loop will do it
//!    ([`FeedbackController::step`]): the command `u_k`, the gain `K_k` and the next state; an
//!    error (a barrier reached, say) is a refusal;
//! 3. **the state's one-step move**: over the hold the state moves at most
//!    `m_i = dt (max(alpha0(x_k), 1) alpha_bar + max_{beta in {beta_lo, beta_hi}} |a_i + beta
//!    (Phi(x_k) u_k)_i|)` on channel `i`, with `a = a_k(x_k, t_k)` the model's known drift
//!    ([`Model::known_drift`], zero by default, when `m_i` is `dt (.. + beta_hi |(Phi u)_i|)`;
//!    an external known drift given at evaluation, [`ExternalDrift`](crate::ExternalDrift), as a
//!    cascade's `-r_dot` is, is not seen: the pre-flight steps the controller with `d = 0`, so
//!    for such a loop it checks the loop without that term),
//!    held against the distance to the walls `d_i = min(x_i - lower_i, upper_i - x_i)` in the
//!    map's coordinates, with the box of the whole hold: on every wall the tighter of
//!    `bounds(t_k)` and `bounds(t_k + dt)` (a funnel's box moves). `m_i >= d_i` (the hold can
//!    leave the box) is a refusal ([`PreflightError::LeavesBox`]), `m_i > warn_fraction d_i` a
//!    warning;
//! 4. **the gain's one-step jump**: `|K_{k+1}|` above `max_gain_ratio max(|K_k|, gain_floor)`
//!    is a warning ([`PreflightWarning::GainJump`]), for every `k < steps`: the gain
//!    `K_steps` at the sample after the last hold is formed too (an error there is a refusal
//!    at step `steps`). With `K_k = 0` and the default `gain_floor = 0`, any growth warns;
//! 5. the next sample is predicted on the worst side, channel by channel: the hold takes
//!    channel `i` anywhere in `x_i + dt [min, max](a_i + beta_lo d_i, a_i + beta_hi d_i) -+ dt
//!    max(alpha0(x_k), 1) alpha_bar` (`d = Phi(x_k) u_k`), and `x_{k+1, i}` is the end of that
//!    interval nearer its wall (so `beta_lo` where the drive points away from the nearer wall,
//!    `beta_hi` where it points toward it, the perturbation always toward it). The channels
//!    choose independently (a worse point than any one `beta` gives).
//!
//! # Limits
//!
//! Step 0 is a bound, not a prediction: with `Phi` and `alpha0` constant over the hold (or
//! bounded there by their values at `x_0`), and for a moving box walls that move monotonically
//! over the hold, a plant that meets the bounds cannot leave the box during the first hold
//! when the pre-flight passes (a proptest checks it). That is the only guarantee. Later steps follow
//! one predicted worst-side point, not the set of reachable states: a plant that moves
//! elsewhere meets a different command, so for `k >= 1` the pre-flight is a strong hint, not
//! a guarantee. It knows nothing of the plant's actuator dynamics (a lag or a delay between
//! `u` and the state), of measurement noise, or of steps after `steps`; the theorems speak of
//! continuous time and are not checked here. Without a box (the identity map) only rules 1, 2
//! and 4 apply.

use super::{Controller, ControllerParams};
use crate::controller::FeedbackController;
use crate::error::{ControlError, ParamError};
use crate::gain::GainLaw;
use crate::map::ConstraintMap;
use crate::model::Model;
use crate::real::{c, to_f64, Real};
use crate::reference::Reference;
use crate::signals::max_one;
use crate::surface::SlidingSurface;
use crate::switching::Switching;
use crate::validate;
use nalgebra::SVector;

/// What the pre-flight is given beside the controller: the rate and the plant's bounds.
/// Validated: built by [`PreflightConfig::new`] and the `with_*` setters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreflightConfig<T: Real> {
    fs: T,
    alpha_bar: T,
    beta_hi: T,
    steps: usize,
    warn_fraction: T,
    max_gain_ratio: T,
    gain_floor: T,
}

impl<T: Real> PreflightConfig<T> {
    /// The rate and the bounds, checked: `fs > 0`, `alpha_bar >= 0`, `beta_hi > 0` (finite);
    /// 3 steps, warnings at half the distance to a wall and at a tenfold gain jump.
    ///
    /// ```
    /// use asmc_core::controller::PreflightConfig;
    /// let cfg = PreflightConfig::new(30.0, 0.1, 1.2)?.with_steps(10)?;
    /// assert_eq!(cfg.steps(), 10);
    /// assert_eq!(PreflightConfig::new(0.0, 0.1, 1.2).unwrap_err().name(), "fs");
    /// # Ok::<(), asmc_core::ParamError>(())
    /// ```
    pub fn new(fs: T, alpha_bar: T, beta_hi: T) -> Result<Self, ParamError> {
        Ok(Self {
            fs: validate::positive("fs", fs)?,
            alpha_bar: validate::non_negative("alpha_bar", alpha_bar)?,
            beta_hi: validate::positive("beta_hi", beta_hi)?,
            steps: 3,
            warn_fraction: c(0.5),
            max_gain_ratio: c(10.0),
            gain_floor: T::zero(),
        })
    }
    /// The same, following `steps` samples (`1 ..= 10_000`).
    pub fn with_steps(mut self, steps: usize) -> Result<Self, ParamError> {
        if !(1..=10_000).contains(&steps) {
            return Err(ParamError::new("steps", steps, "in 1 ..= 10000"));
        }
        self.steps = steps;
        Ok(self)
    }
    /// The same, warning when a hold can carry the state more than `fraction` (in `(0, 1]`)
    /// of the way to a wall.
    pub fn with_warn_fraction(mut self, fraction: T) -> Result<Self, ParamError> {
        if !(fraction > T::zero() && fraction <= T::one()) {
            return Err(ParamError::new(
                "warn_fraction",
                to_f64(fraction),
                "in (0, 1]",
            ));
        }
        self.warn_fraction = fraction;
        Ok(self)
    }
    /// The same, warning when the gain's magnitude grows by more than `ratio` (`>= 1`, finite)
    /// in one sample.
    pub fn with_max_gain_ratio(mut self, ratio: T) -> Result<Self, ParamError> {
        let ratio = validate::finite("max_gain_ratio", ratio)?;
        if !(ratio >= T::one()) {
            return Err(ParamError::new("max_gain_ratio", to_f64(ratio), ">= 1"));
        }
        self.max_gain_ratio = ratio;
        Ok(self)
    }
    /// The same, measuring a gain jump against `max(|K_k|, floor)` (`floor >= 0`, finite;
    /// default 0): with a gain that starts at zero, `floor` is the absolute size below which
    /// a growth does not warn (with the default 0, any growth from zero warns).
    pub fn with_gain_floor(mut self, floor: T) -> Result<Self, ParamError> {
        self.gain_floor = validate::non_negative("gain_floor", floor)?;
        Ok(self)
    }
    /// The sampling rate `fs` (Hz).
    pub fn fs(&self) -> T {
        self.fs
    }
    /// `alpha_bar` of Assumption 1: `||alpha|| <= max(alpha0(x), 1) alpha_bar`.
    pub fn alpha_bar(&self) -> T {
        self.alpha_bar
    }
    /// The input gain's upper bound `beta_hi`.
    pub fn beta_hi(&self) -> T {
        self.beta_hi
    }
    /// How many samples are followed.
    pub fn steps(&self) -> usize {
        self.steps
    }
    /// The fraction of the distance to a wall above which a move warns.
    pub fn warn_fraction(&self) -> T {
        self.warn_fraction
    }
    /// The one-step growth factor of the gain above which the pre-flight warns.
    pub fn max_gain_ratio(&self) -> T {
        self.max_gain_ratio
    }
    /// The gain magnitude a jump is measured against at least.
    pub fn gain_floor(&self) -> T {
        self.gain_floor
    }
}

/// Why the pre-flight refuses a rate, with the numbers.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PreflightError {
    /// The configuration or the controller's own step rule refuses the rate (law (9):
    /// `rho eta / fs < 1`), or `beta_hi < beta_lo`.
    #[error("{0}")]
    Parameter(ParamError),
    /// The controller failed at a predicted sample.
    #[error("pre-flight step {step}: {error}")]
    Controller {
        /// The sample (0 = the start).
        step: usize,
        /// What the controller returned.
        error: ControlError,
    },
    /// One hold can carry the state to or past a wall.
    #[error(
        "pre-flight step {step} (t = {t}): channel {channel} can move {move_bound} in one \
         sample at fs = {fs} but is {distance} from the wall (gain {gain})"
    )]
    LeavesBox {
        /// The sample.
        step: usize,
        /// Its time.
        t: f64,
        /// The channel.
        channel: usize,
        /// The bound `m_i` on the move over the hold.
        move_bound: f64,
        /// The distance `d_i` to the nearer wall.
        distance: f64,
        /// The gain's magnitude at that sample.
        gain: f64,
        /// The rate.
        fs: f64,
    },
}

/// A pre-flight's warning: admissible, but close.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PreflightWarning {
    /// A hold can carry the state more than `warn_fraction` of the way to a wall.
    NearWall {
        /// The sample.
        step: usize,
        /// Its time.
        t: f64,
        /// The channel.
        channel: usize,
        /// The bound on the move.
        move_bound: f64,
        /// The distance to the nearer wall.
        distance: f64,
    },
    /// The gain's magnitude grew by more than `max_gain_ratio` in one sample.
    GainJump {
        /// The sample at which the larger gain was formed.
        step: usize,
        /// Its time.
        t: f64,
        /// The gain at the sample before.
        from: f64,
        /// The gain at this sample.
        to: f64,
    },
}

/// What a passed pre-flight found: the worst numbers and the first warning, if any.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Preflight {
    /// Samples followed.
    pub steps: usize,
    /// The largest `m_i / d_i` met (0 without a box): below 1 passes.
    pub worst_wall_ratio: f64,
    /// The largest one-step growth factor of the gain's magnitude met (1 if it never grew).
    pub worst_gain_ratio: f64,
    /// The first warning, if any.
    pub warning: Option<PreflightWarning>,
}

impl<T: Real, const N: usize, Mo, Ma, S, R, G, W>
    Controller<Mo, Ma, S, R, G, W, ControllerParams<T, N>>
where
    Mo: Model<T, N>,
    Ma: ConstraintMap<T, N>,
    S: SlidingSurface<T, N>,
    R: Reference<T, N>,
    G: GainLaw<T, N>,
    W: Switching<T, N>,
{
    /// The sampling pre-flight from `(t0, x0)` (the rule and its limits are in the module's
    /// documentation, [`preflight`](crate::controller::preflight)). Allocation-free.
    pub fn preflight(
        &self,
        t0: T,
        x0: &SVector<T, N>,
        cfg: &PreflightConfig<T>,
    ) -> Result<Preflight, PreflightError> {
        if cfg.beta_hi < self.model().beta_lo() {
            return Err(PreflightError::Parameter(ParamError::new(
                "beta_hi",
                to_f64(cfg.beta_hi),
                format_args!(">= beta_lo = {}", to_f64(self.model().beta_lo())),
            )));
        }
        let dt = T::one() / cfg.fs;
        self.check_step(dt).map_err(PreflightError::Parameter)?;
        let fail = |step, error| PreflightError::Controller { step, error };
        let (mut t, mut x) = (t0, *x0);
        let mut state = self.initial_state(t0, x0).map_err(|e| fail(0, e))?;
        let mut report = Preflight {
            steps: cfg.steps,
            worst_wall_ratio: 0.0,
            worst_gain_ratio: 1.0,
            warning: None,
        };
        let mut previous_gain: Option<T> = None;
        // Sample `steps` is evaluated only for the gain it forms (rule 4 on the last hold).
        for step in 0..=cfg.steps {
            let (ev, next) = self.step(t, &x, &state, dt).map_err(|e| fail(step, e))?;
            let gain = ev.signals.gain.magnitude(&ev.signals.e);
            if let Some(before) = previous_gain {
                // A jump is measured against max(|K_k|, gain_floor): from K_k = 0 the floor
                // is the absolute threshold.
                let base = before.max(cfg.gain_floor);
                let (ratio, jumped) = if base > T::zero() {
                    (to_f64(gain / base), gain > cfg.max_gain_ratio * base)
                } else if gain > T::zero() {
                    (f64::INFINITY, true)
                } else {
                    (1.0, false)
                };
                report.worst_gain_ratio = report.worst_gain_ratio.max(ratio);
                if jumped && report.warning.is_none() {
                    report.warning = Some(PreflightWarning::GainJump {
                        step,
                        t: to_f64(t),
                        from: to_f64(before),
                        to: to_f64(gain),
                    });
                }
            }
            if step == cfg.steps {
                break;
            }
            previous_gain = Some(gain);
            let drive = self.model().regressor(&x) * ev.u;
            let known = self.model().known_drift(&x, t);
            let perturbation = max_one(self.model().alpha0(&x)) * cfg.alpha_bar;
            // max over beta in [beta_lo, beta_hi] of |a + beta d| (= beta_hi |d| for a = 0).
            let (lo, hi) = (self.model().beta_lo(), cfg.beta_hi);
            let move_bound = drive.zip_map(&known, |v, a| {
                dt * (perturbation + (a + lo * v).abs().max((a + hi * v).abs()))
            });
            let mut predicted = x;
            if let Some((lower, upper)) = self.tightest_box(t, dt) {
                for i in 0..N {
                    let distance = (x[i] - lower[i]).min(upper[i] - x[i]);
                    let ratio = to_f64(move_bound[i] / distance);
                    report.worst_wall_ratio = report.worst_wall_ratio.max(ratio);
                    if !(move_bound[i] < distance) {
                        return Err(PreflightError::LeavesBox {
                            step,
                            t: to_f64(t),
                            channel: i,
                            move_bound: to_f64(move_bound[i]),
                            distance: to_f64(distance),
                            gain: to_f64(gain),
                            fs: to_f64(cfg.fs),
                        });
                    }
                    if move_bound[i] > cfg.warn_fraction * distance && report.warning.is_none() {
                        report.warning = Some(PreflightWarning::NearWall {
                            step,
                            t: to_f64(t),
                            channel: i,
                            move_bound: to_f64(move_bound[i]),
                            distance: to_f64(distance),
                        });
                    }
                    // The worst side: the end of the reachable interval
                    // x_i + dt [min, max](beta drive_i) -+ dt perturbation nearer its wall.
                    let (slow, fast) = (
                        known[i] + self.model().beta_lo() * drive[i],
                        known[i] + cfg.beta_hi * drive[i],
                    );
                    let low_end = x[i] + dt * (slow.min(fast) - perturbation);
                    let high_end = x[i] + dt * (slow.max(fast) + perturbation);
                    predicted[i] = if upper[i] - high_end < low_end - lower[i] {
                        high_end
                    } else {
                        low_end
                    };
                }
            } else {
                predicted += drive * (dt * cfg.beta_hi) + known * dt;
            }
            t += dt;
            x = predicted;
            state = next;
        }
        Ok(report)
    }

    /// The map's box over the hold `[t, t + dt]`: the tighter of its bounds at both ends on
    /// every wall (exact for walls that move monotonically over a hold).
    #[allow(clippy::type_complexity)] // a pair of bounds, as `ConstraintMap::bounds` gives
    fn tightest_box(&self, t: T, dt: T) -> Option<(SVector<T, N>, SVector<T, N>)> {
        let (lower, upper) = self.map().bounds(t)?;
        Some(match self.map().bounds(t + dt) {
            Some((lower_end, upper_end)) => (
                lower.zip_map(&lower_end, |a, b| a.max(b)),
                upper.zip_map(&upper_end, |a, b| a.min(b)),
            ),
            None => (lower, upper),
        })
    }
}
