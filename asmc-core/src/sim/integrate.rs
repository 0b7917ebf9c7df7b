//! Fixed-step RK4 and the Dormand-Prince 5(4) embedded pair ([`dopri5`](super::dopri5)), over
//! any [`StateSpace`], with a bound on work, a typed stop for a step that cannot advance time,
//! and the location of an event inside the step in which it happens
//! ([`locate`](super::locate)).
//!
//! Hand-written rather than taken from `ode_solvers`, `differential-equations` or `diffsol`:
//! those integrate `SVector`/`DVector` states (or, for diffsol, sparse matrix-backed systems with a
//! heavy dependency tree), while a hybrid simulation here integrates composite states with
//! discrete parts (latched commands, phase switches) and must stop exactly at sample instants
//! and plant events. Both methods are short and tested against closed forms.

use super::dopri5;
use super::locate::{locate, Halt, Probe};
use crate::real::{c, to_f64, Real};
use crate::state::StateSpace;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// The integration method for each continuous segment. Non-exhaustive: a method may be added
/// (`ExactFlow` was), so a match outside this crate needs a wildcard arm.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[non_exhaustive]
pub enum Integrator<T: Real> {
    /// Classical fourth-order Runge-Kutta with steps of at most `max_step` (each segment is
    /// split into equal steps).
    Rk4 {
        /// Largest step.
        max_step: T,
    },
    /// Dormand-Prince 5(4) with error control (`rtol`, `atol`) and steps of at most `max_step`.
    Dopri5 {
        /// Relative tolerance.
        rtol: T,
        /// Absolute tolerance.
        atol: T,
        /// Largest step.
        max_step: T,
    },
    /// The plant's closed-form flow over each segment between events
    /// ([`Plant::exact_flow`](crate::Plant::exact_flow)): no integrator steps, exact up to
    /// round-off, one flow (counted as one accepted step) per segment. Sampled runs only,
    /// with [`ControllerUpdate::ForwardEuler`](super::ControllerUpdate::ForwardEuler), over a
    /// plant (in a mode) that has a closed form: anything else is refused before a run with a
    /// [`ParamError`](crate::ParamError) naming `integrator`; [`integrate`], which has no
    /// plant, stops at once with [`IntegrationLimit::NoExactFlow`].
    ExactFlow,
}

/// Counters of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct StepStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps (adaptive method only), including those rejected because a trial stage
    /// could not be evaluated (the trial state left the controller's domain).
    pub rejected: usize,
    /// Steps taken although they failed the error test at the smallest step (adaptive method
    /// only; counted in `accepted` too). Non-zero means the tolerance was not met somewhere.
    pub forced: usize,
    /// The time at which the first forced step started (`None` when `forced == 0`): the
    /// integration is within its tolerance up to there.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub first_forced_at: Option<f64>,
}

impl StepStats {
    /// Steps attempted: accepted and rejected (what the work budget counts).
    pub fn attempted(&self) -> usize {
        self.accepted.saturating_add(self.rejected)
    }
}

/// Why an integration stopped before its end although every evaluation succeeded.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize))]
#[non_exhaustive]
pub enum IntegrationLimit {
    /// The next step `h` could not advance time from `t` (`t + h == t` in floating point, or
    /// `h` not positive): without this stop the integration would never end.
    StepSizeTooSmall {
        /// Time reached.
        t: f64,
        /// The step that could not advance it.
        h: f64,
    },
    /// The work budget (integrator steps attempted, accepted and rejected) was used up.
    WorkBudgetExhausted {
        /// Time reached.
        t: f64,
        /// Steps attempted when it stopped.
        steps: usize,
    },
    /// The method is [`Integrator::ExactFlow`] and what is integrated has no closed-form flow:
    /// [`integrate`]'s `f` alone (it has no plant), or a plant whose
    /// [`Plant::exact_flow`](crate::Plant::exact_flow) refused a segment after accepting the
    /// run.
    NoExactFlow {
        /// Time reached.
        t: f64,
        /// Why, in words.
        reason: &'static str,
    },
}

/// Why [`integrate`] did not reach its end time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IntegrateError<E> {
    /// `f` or `after` returned this error.
    Callback(E),
    /// A step could not advance time, or the default work budget
    /// ([`DEFAULT_MAX_STEPS`](super::DEFAULT_MAX_STEPS) steps counted in `stats`) was used up.
    Limit(IntegrationLimit),
}

impl<E> From<IntegrationLimit> for IntegrateError<E> {
    fn from(l: IntegrationLimit) -> Self {
        IntegrateError::Limit(l)
    }
}

/// Integrates `y' = f(t, y)` over `[t0, t1]`, calling `after(t, &mut y)` after every accepted
/// step; `after` may take discrete transitions on `y` and returns whether it changed it. The
/// flag must be honest: RK4 and Dopri5 keep the discrete part of their stage buffers from the
/// last reported change (the stages are written in place by `StateSpace::set_axpy`), so an
/// `after` that changes it and returns `false` leaves a stale discrete part in the next step.
/// `h_hint` carries the adaptive step size from one segment to the next.
///
/// Errors of `f` or `after` stop the integration and are returned
/// ([`IntegrateError::Callback`]); so are a step that cannot advance time and a run past
/// [`DEFAULT_MAX_STEPS`](super::DEFAULT_MAX_STEPS) attempted steps (counted in `stats`,
/// [`IntegrateError::Limit`]). Events are not located here: the simulators do that.
#[allow(clippy::too_many_arguments)]
pub fn integrate<T, S, E, F, A>(
    method: &Integrator<T>,
    t0: T,
    t1: T,
    y0: S,
    h_hint: &mut T,
    stats: &mut StepStats,
    mut f: F,
    mut after: A,
) -> Result<S, IntegrateError<E>>
where
    T: Real,
    S: StateSpace<T>,
    F: FnMut(T, &S) -> Result<S, E>,
    A: FnMut(T, &mut S) -> Result<bool, E>,
{
    let seg = Segment {
        method,
        max_steps: super::DEFAULT_MAX_STEPS,
        event_tol: None,
    };
    integrate_segment(
        &seg,
        t0,
        t1,
        y0,
        h_hint,
        stats,
        &mut |t, y: &S| f(t, y).map_err(IntegrateError::Callback),
        &mut |t, y: &mut S| after(t, y).map_err(IntegrateError::Callback),
        &mut |_, _: &S| Ok(()),
    )
    .map_err(|h| h.reason)
}

/// What the simulators tell the integrator besides the method.
pub(crate) struct Segment<'m, T: Real> {
    /// The method.
    pub method: &'m Integrator<T>,
    /// Stop with [`IntegrationLimit::WorkBudgetExhausted`] once `stats.attempted()` reaches
    /// this.
    pub max_steps: usize,
    /// Locate an event (an error of `after`, or of a stage that cannot be avoided) to this
    /// time tolerance inside its step; `None`: report it at the step's end, unlocated.
    pub event_tol: Option<T>,
}

/// Integrates over `[t0, t1]` as [`integrate`] does, with the segment's work budget, and, when
/// `after` or an unavoidable stage fails, locates the event inside its step: `check(t, y)` is
/// the side-effect-free test that `after` makes (`Err` past the event).
///
/// On `Err`, the [`Halt`] holds the reason and the state and time where the run stops: the
/// located point, or the last accepted one when nothing was located.
#[allow(clippy::too_many_arguments)]
pub(crate) fn integrate_segment<T, S, E, F, A, K>(
    seg: &Segment<'_, T>,
    t0: T,
    t1: T,
    y0: S,
    h_hint: &mut T,
    stats: &mut StepStats,
    f: &mut F,
    after: &mut A,
    check: &mut K,
) -> Result<S, Halt<T, S, E>>
where
    T: Real,
    S: StateSpace<T>,
    E: From<IntegrationLimit>,
    F: FnMut(T, &S) -> Result<S, E>,
    A: FnMut(T, &mut S) -> Result<bool, E>,
    K: FnMut(T, &S) -> Result<(), E>,
{
    let span = t1 - t0;
    if !(span > T::zero()) {
        return Ok(y0);
    }
    match *seg.method {
        Integrator::Rk4 { max_step } => rk4(seg, max_step, t0, t1, y0, stats, f, after, check),
        Integrator::Dopri5 {
            rtol,
            atol,
            max_step,
        } => dopri5::integrate(
            seg,
            dopri5::Settings {
                rtol,
                atol,
                max_step,
            },
            t0,
            t1,
            y0,
            h_hint,
            stats,
            f,
            after,
            check,
        ),
        Integrator::ExactFlow => Err(no_exact_flow(t0, y0)),
    }
}

/// The stop of [`Integrator::ExactFlow`] given a vector field alone (out of line, so that the
/// numerical methods' code is laid out as without it).
#[cold]
#[inline(never)]
fn no_exact_flow<T: Real, S, E: From<IntegrationLimit>>(t0: T, y0: S) -> Halt<T, S, E> {
    Halt {
        reason: IntegrationLimit::NoExactFlow {
            t: to_f64(t0),
            reason: "an integration of a vector field alone has no closed-form flow \
                     (Integrator::ExactFlow needs a plant's Plant::exact_flow)",
        }
        .into(),
        t: t0,
        state: y0,
    }
}

/// The stop when `stats` has used the budget, at `(t, y)`.
pub(crate) fn budget_stop<T: Real, S, E: From<IntegrationLimit>>(
    seg: &Segment<'_, T>,
    stats: &StepStats,
    t: T,
    y: &S,
) -> Option<Halt<T, S, E>>
where
    S: Clone,
{
    (stats.attempted() >= seg.max_steps).then(|| budget_halt(stats, t, y))
}

/// The work budget's stop at `t`, for a caller that has seen the budget used up
/// ([`budget_stop`]'s condition).
pub(crate) fn budget_halt<T: Real, S: Clone, E: From<IntegrationLimit>>(
    stats: &StepStats,
    t: T,
    y: &S,
) -> Halt<T, S, E> {
    Halt {
        reason: IntegrationLimit::WorkBudgetExhausted {
            t: to_f64(t),
            steps: stats.attempted(),
        }
        .into(),
        t,
        state: y.clone(),
    }
}

/// The stop for a step `h` that does not advance time from `t`, if it does not.
pub(crate) fn stalled<T: Real, S: Clone, E: From<IntegrationLimit>>(
    t: T,
    h: T,
    y: &S,
) -> Option<Halt<T, S, E>> {
    (!(h > T::zero() && t + h > t)).then(|| Halt {
        reason: IntegrationLimit::StepSizeTooSmall {
            t: to_f64(t),
            h: to_f64(h),
        }
        .into(),
        t,
        state: y.clone(),
    })
}

/// Fixed-step RK4 over `[t0, t1]` in equal steps of at most `max_step`. An event is located
/// by re-integrating the failed step from its start with a shortened step (one RK4 step of
/// the located length, so the located state is the method's own solution there).
#[allow(clippy::too_many_arguments)]
fn rk4<T, S, E, F, A, K>(
    seg: &Segment<'_, T>,
    max_step: T,
    t0: T,
    t1: T,
    y0: S,
    stats: &mut StepStats,
    f: &mut F,
    after: &mut A,
    check: &mut K,
) -> Result<S, Halt<T, S, E>>
where
    T: Real,
    S: StateSpace<T>,
    E: From<IntegrationLimit>,
    F: FnMut(T, &S) -> Result<S, E>,
    A: FnMut(T, &mut S) -> Result<bool, E>,
    K: FnMut(T, &S) -> Result<(), E>,
{
    let n = num_steps(t1 - t0, max_step);
    let h = (t1 - t0) / c::<T>(n as f64);
    if let Some(halt) = stalled(t0, h, &y0) {
        return Err(halt);
    }
    // Two buffers, the state and the next one, whose roles swap at each accepted step: a
    // step writes its stages and result into the other buffer, which holds the state's
    // discrete part (StateSpace::set_axpy), so a state with a large discrete part (a delay
    // line) is not copied per step. Re-synchronised only when `after` changed the state.
    let mut buf = [y0.clone(), y0];
    let mut cur = 1;
    for i in 0..n {
        let t = t0 + h * c::<T>(i as f64);
        let (y, next) = current_and_next(&mut buf, cur);
        if let Some(halt) = budget_stop(seg, stats, t, y) {
            return Err(halt);
        }
        let t_next = if i + 1 == n {
            t1
        } else {
            t0 + h * c::<T>((i + 1) as f64)
        };
        let failed = match rk4_step(f, t, y, h, next) {
            Ok(()) => {
                stats.accepted += 1;
                match after(t_next, next) {
                    Ok(changed) => {
                        if changed {
                            // The old state (the next step's buffer) must hold the new
                            // state's discrete part.
                            y.clone_from(next);
                        }
                        cur = 1 - cur;
                        continue;
                    }
                    Err(e) => (e, Some(next.clone())),
                }
            }
            Err(e) => (e, None),
        };
        let y = y.clone();
        let probe = |ts: T, ys: &S, s: T| -> Probe<S, E> {
            let mut y_end = ys.clone();
            rk4_step(f, ts, ys, s, &mut y_end).map_err(|e| (e, None))?;
            match check(ts + s, &y_end) {
                Ok(()) => Ok(y_end),
                Err(e) => Err((e, Some(y_end))),
            }
        };
        return Err(locate(seg.event_tol, t, y, t_next - t, failed, probe));
    }
    let [a, b] = buf;
    Ok(if cur == 0 { a } else { b })
}

/// The state (`buf[cur]`) and the other buffer, mutably.
#[inline]
fn current_and_next<S>(buf: &mut [S; 2], cur: usize) -> (&mut S, &mut S) {
    let (a, b) = buf.split_at_mut(1);
    if cur == 0 {
        (&mut a[0], &mut b[0])
    } else {
        (&mut b[0], &mut a[0])
    }
}

fn num_steps<T: Real>(span: T, max_step: T) -> usize {
    let r = span / max_step;
    // Tolerate round-off so that a span equal to a whole number of steps is not split once more.
    let r = r * (T::one() - c::<T>(1e-9));
    let n: f64 = to_f64(r.ceil());
    // A NaN or an astronomically large count saturates; the step-size check then stops it.
    (n.max(1.0)) as usize
}

/// One RK4 step from `(t, y)` into `out`, which holds `y`'s discrete part (a clone of `y`,
/// or of a state with the same discrete part): every stage and then the result are set into
/// it ([`StateSpace::set_axpy`], [`StateSpace::axpy_assign`]), so a state's discrete part (a
/// delay line) is not copied. The arithmetic is that of
/// `y + h/6 k1 + h/3 k2 + h/3 k3 + h/6 k4`, summed left to right.
#[inline]
fn rk4_step<T: Real, S: StateSpace<T>, E, F: FnMut(T, &S) -> Result<S, E>>(
    f: &mut F,
    t: T,
    y: &S,
    h: T,
    out: &mut S,
) -> Result<(), E> {
    let half = c::<T>(0.5);
    let k1 = f(t, y)?;
    out.set_axpy(y, h * half, &k1);
    let k2 = f(t + h * half, out)?;
    out.set_axpy(y, h * half, &k2);
    let k3 = f(t + h * half, out)?;
    out.set_axpy(y, h, &k3);
    let k4 = f(t + h, out)?;
    let sixth = h / c::<T>(6.0);
    let third = h / c::<T>(3.0);
    out.set_axpy(y, sixth, &k1);
    out.axpy_assign(third, &k2);
    out.axpy_assign(third, &k3);
    out.axpy_assign(sixth, &k4);
    Ok(())
}
