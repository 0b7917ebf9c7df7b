//! Event location inside an integrator step: bisection on the step's own solution.
//!
//! A stop event (a monitored constraint left, the output lost, a non-finite state, a
//! controller error at an accepted point) is first seen at the end of the step `[t_a, t_a + h]`
//! in which it happens, or at a stage of that step that cannot be avoided. The event is then
//! located by bisection on the offset `s` in `(0, h]`: the probe at `s` is one step of the same
//! method from the step's start `(t_a, y_a)` with length `s` (for RK4 one RK4 step, for
//! Dopri5 one Dormand-Prince step from the same first stage), followed by the side-effect-free
//! check the simulator makes after a step. The probe succeeds at `0` (the step's start was
//! accepted) and fails at `h`; bisection keeps that bracket until it is at most the tolerance
//! wide, so the located time `t_a + hi` is the first probed time at which the event has
//! happened, at most `tol` after the last probed time at which it had not. A step that
//! leaves and re-enters within itself is not seen (as before location).

use crate::real::{c, Real};

/// How a segment's integration ended early: the reason, and the time and state where the run
/// stops (the located point, or the last accepted one when nothing was located).
#[derive(Debug, Clone)]
pub(crate) struct Halt<T, S, E> {
    /// Why.
    pub reason: E,
    /// The time of `state`.
    pub t: T,
    /// The state at `t`.
    pub state: S,
}

/// A probe's result: the state at the probed time, or the failure with the state when the step
/// itself could be made (only the check failed).
pub(crate) type Probe<S, E> = Result<S, (E, Option<S>)>;

/// Locates the event of the failed step from `(t_a, y_a)` of length `len`, whose failure is
/// `failed` (with the step's end state when the step could be made), to `tol`; with no
/// tolerance, stops at the step's start, unlocated. `probe(s)` makes the step of length `s`.
pub(crate) fn locate<T: Real, S, E>(
    tol: Option<T>,
    t_a: T,
    y_a: S,
    len: T,
    failed: (E, Option<S>),
    mut probe: impl FnMut(T) -> Probe<S, E>,
) -> Halt<T, S, E> {
    let (mut reason, mut hi_state) = failed;
    let Some(tol) = tol else {
        return Halt {
            reason,
            t: t_a,
            state: y_a,
        };
    };
    let (mut lo, mut hi) = (T::zero(), len);
    let mut lo_state = y_a;
    // At most ~60 halvings in f64 before the bracket stops shrinking.
    while hi - lo > tol {
        let mid = lo + (hi - lo) * c::<T>(0.5);
        if !(mid > lo && mid < hi) {
            break;
        }
        match probe(mid) {
            Ok(y) => {
                lo = mid;
                lo_state = y;
            }
            Err((e, y)) => {
                hi = mid;
                reason = e;
                hi_state = y;
            }
        }
    }
    match hi_state {
        Some(state) => Halt {
            reason,
            t: t_a + hi,
            state,
        },
        // The step to `hi` could not be made (a stage failed): the last good point, `tol` before.
        None => Halt {
            reason,
            t: t_a + lo,
            state: lo_state,
        },
    }
}
