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

/// Restarts of the bisection after a stage failure (see [`locate`]).
const ROUNDS: usize = 4;

/// The bracket of a bisection, as offsets from its start: the probe succeeds at `lo` (with
/// `lo_state`) and fails at `hi` (with `reason`, and `hi_state` when the step could be made).
struct Bracket<T, S, E> {
    lo: T,
    lo_state: S,
    hi: T,
    reason: E,
    hi_state: Option<S>,
}

impl<T: Real, S, E> Bracket<T, S, E> {
    /// Halves the bracket until it is at most `tol` wide (or cannot shrink in floating point).
    fn bisect(&mut self, tol: T, mut probe: impl FnMut(T) -> Probe<S, E>) {
        // At most ~60 halvings in f64 before the bracket stops shrinking.
        while self.hi - self.lo > tol {
            let mid = self.lo + (self.hi - self.lo) * c::<T>(0.5);
            if !(mid > self.lo && mid < self.hi) {
                break;
            }
            self.take(mid, probe(mid));
        }
    }
    fn take(&mut self, s: T, r: Probe<S, E>) {
        match r {
            Ok(y) => {
                self.lo = s;
                self.lo_state = y;
            }
            Err((e, y)) => {
                self.hi = s;
                self.reason = e;
                self.hi_state = y;
            }
        }
    }
}

/// Locates the event of the failed step from `(t_a, y_a)` of length `len`, whose failure is
/// `failed` (with the step's end state when the step could be made), to `tol`; with no
/// tolerance, stops at the step's start, unlocated. `probe(t, y, s)` makes the step of length
/// `s` from `(t, y)` and checks its end.
///
/// Where the located failure is a stage's (the step's stage states, predictors of the solution,
/// leave the domain before the solution does), the bisection restarts from the last good point
/// with a bracket grown from there, at most [`ROUNDS`] times: the predictors' error shrinks
/// with the step (as `s^3` for RK4's last stage), so the restarts converge to the crossing of
/// the solution, or to the first point from which no step can be made.
pub(crate) fn locate<T: Real, S: Clone, E>(
    tol: Option<T>,
    t_a: T,
    y_a: S,
    len: T,
    failed: (E, Option<S>),
    mut probe: impl FnMut(T, &S, T) -> Probe<S, E>,
) -> Halt<T, S, E> {
    let (reason, hi_state) = failed;
    let Some(tol) = tol else {
        return Halt {
            reason,
            t: t_a,
            state: y_a,
        };
    };
    let end = t_a + len;
    let (mut t_s, mut y_s) = (t_a, y_a.clone());
    let mut b = Bracket {
        lo: T::zero(),
        lo_state: y_a,
        hi: len,
        reason,
        hi_state,
    };
    for round in 0..ROUNDS {
        b.bisect(tol, |s| probe(t_s, &y_s, s));
        if b.hi_state.is_some() || b.lo == T::zero() || round + 1 == ROUNDS {
            break;
        }
        // A stage failed at `hi`: restart from `lo`, growing the bracket until a probe fails.
        t_s += b.lo;
        y_s = b.lo_state.clone();
        let mut s = b.hi - b.lo;
        b.lo = T::zero();
        loop {
            let r = probe(t_s, &y_s, s);
            let failed = r.is_err();
            b.take(s, r);
            if failed {
                break;
            }
            if !(t_s + s < end) {
                // Every step to the failed step's end can be made from here: stop there.
                return Halt {
                    reason: b.reason,
                    t: t_s + s,
                    state: b.lo_state,
                };
            }
            s = (s + s).min(end - t_s);
        }
    }
    match b.hi_state {
        Some(state) => Halt {
            reason: b.reason,
            t: t_s + b.hi,
            state,
        },
        // The step to `hi` could not be made (a stage failed): the last good point, `tol` before.
        None => Halt {
            reason: b.reason,
            t: t_s + b.lo,
            state: b.lo_state,
        },
    }
}
