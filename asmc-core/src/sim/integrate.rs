//! Fixed-step RK4 and the Dormand-Prince 5(4) embedded pair, over any [`StateSpace`].
//!
//! Hand-written rather than taken from `ode_solvers`, `differential-equations` or `diffsol`:
//! those integrate `SVector`/`DVector` states (or, for diffsol, sparse matrix-backed systems with a
//! heavy dependency tree), while a hybrid simulation here integrates composite states with
//! discrete parts (latched commands, phase switches) and must stop exactly at sample instants
//! and plant events. Both methods are short and tested against closed forms.

use crate::real::{c, Real};
use crate::state::StateSpace;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// The integration method for each continuous segment.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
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
}

/// Counters of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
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
}

/// Integrates `y' = f(t, y)` over `[t0, t1]`, calling `after(t, &mut y)` after every accepted
/// step; `after` may take discrete transitions on `y` and returns whether it changed it.
/// `h_hint` carries the adaptive step size from one segment to the next.
///
/// Errors of `f` or `after` stop the integration and are returned.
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
) -> Result<S, E>
where
    T: Real,
    S: StateSpace<T>,
    F: FnMut(T, &S) -> Result<S, E>,
    A: FnMut(T, &mut S) -> Result<bool, E>,
{
    let span = t1 - t0;
    if span <= T::zero() {
        return Ok(y0);
    }
    match *method {
        Integrator::Rk4 { max_step } => {
            let n = num_steps(span, max_step);
            let h = span / c::<T>(n as f64);
            let mut y = y0;
            for i in 0..n {
                let t = t0 + h * c::<T>(i as f64);
                y = rk4_step(&mut f, t, &y, h)?;
                stats.accepted += 1;
                let t_next = if i + 1 == n {
                    t1
                } else {
                    t0 + h * c::<T>((i + 1) as f64)
                };
                after(t_next, &mut y)?;
            }
            Ok(y)
        }
        Integrator::Dopri5 {
            rtol,
            atol,
            max_step,
        } => dopri5(
            &mut f, &mut after, t0, t1, y0, rtol, atol, max_step, h_hint, stats,
        ),
    }
}

fn num_steps<T: Real>(span: T, max_step: T) -> usize {
    let r = span / max_step;
    // Tolerate round-off so that a span equal to a whole number of steps is not split once more.
    let r = r * (T::one() - c::<T>(1e-9));
    let n: f64 = crate::real::to_f64(r.ceil());
    (n.max(1.0)) as usize
}

#[inline]
fn rk4_step<T: Real, S: StateSpace<T>, E, F: FnMut(T, &S) -> Result<S, E>>(
    f: &mut F,
    t: T,
    y: &S,
    h: T,
) -> Result<S, E> {
    let half = c::<T>(0.5);
    let k1 = f(t, y)?;
    let k2 = f(t + h * half, &y.axpy(h * half, &k1))?;
    let k3 = f(t + h * half, &y.axpy(h * half, &k2))?;
    let k4 = f(t + h, &y.axpy(h, &k3))?;
    let sixth = h / c::<T>(6.0);
    let third = h / c::<T>(3.0);
    Ok(y.axpy(sixth, &k1)
        .axpy(third, &k2)
        .axpy(third, &k3)
        .axpy(sixth, &k4))
}

#[allow(clippy::too_many_arguments)]
fn dopri5<T, S, E, F, A>(
    f: &mut F,
    after: &mut A,
    t0: T,
    t1: T,
    y0: S,
    rtol: T,
    atol: T,
    max_step: T,
    h_hint: &mut T,
    stats: &mut StepStats,
) -> Result<S, E>
where
    T: Real,
    S: StateSpace<T>,
    F: FnMut(T, &S) -> Result<S, E>,
    A: FnMut(T, &mut S) -> Result<bool, E>,
{
    // Dormand & Prince (1980) coefficients.
    let a21 = c::<T>(1.0 / 5.0);
    let (a31, a32) = (c::<T>(3.0 / 40.0), c::<T>(9.0 / 40.0));
    let (a41, a42, a43) = (
        c::<T>(44.0 / 45.0),
        c::<T>(-56.0 / 15.0),
        c::<T>(32.0 / 9.0),
    );
    let (a51, a52, a53, a54) = (
        c::<T>(19372.0 / 6561.0),
        c::<T>(-25360.0 / 2187.0),
        c::<T>(64448.0 / 6561.0),
        c::<T>(-212.0 / 729.0),
    );
    let (a61, a62, a63, a64, a65) = (
        c::<T>(9017.0 / 3168.0),
        c::<T>(-355.0 / 33.0),
        c::<T>(46732.0 / 5247.0),
        c::<T>(49.0 / 176.0),
        c::<T>(-5103.0 / 18656.0),
    );
    let (b1, b3, b4, b5, b6) = (
        c::<T>(35.0 / 384.0),
        c::<T>(500.0 / 1113.0),
        c::<T>(125.0 / 192.0),
        c::<T>(-2187.0 / 6784.0),
        c::<T>(11.0 / 84.0),
    );
    // e_i = b_i - b*_i (5th minus 4th order weights).
    let (e1, e3, e4, e5, e6, e7) = (
        c::<T>(71.0 / 57600.0),
        c::<T>(-71.0 / 16695.0),
        c::<T>(71.0 / 1920.0),
        c::<T>(-17253.0 / 339200.0),
        c::<T>(22.0 / 525.0),
        c::<T>(-1.0 / 40.0),
    );
    let (c2, c3, c4, c5) = (c::<T>(0.2), c::<T>(0.3), c::<T>(0.8), c::<T>(8.0 / 9.0));

    let mut t = t0;
    let mut y = y0;
    let span = t1 - t0;
    let mut h = if *h_hint > T::zero() {
        *h_hint
    } else {
        span.min(max_step) * c::<T>(0.1)
    };
    let h_min = span * c::<T>(1e-12);
    let mut k1 = f(t, &y)?;
    loop {
        let remaining = t1 - t;
        if remaining <= h_min {
            break;
        }
        h = h.min(max_step);
        let last = h >= remaining;
        let hs = if last { remaining } else { h };

        let t_new = if last { t1 } else { t + hs };
        // Trial stages: an error there (a trial state outside the controller's domain) rejects
        // the step and shortens it; only errors at accepted points end the integration.
        let trial = (|| -> Result<(S, S, S, S, S, S), E> {
            let y2 = y.axpy(hs * a21, &k1);
            let k2 = f(t + hs * c2, &y2)?;
            let y3 = y.axpy(hs * a31, &k1).axpy(hs * a32, &k2);
            let k3 = f(t + hs * c3, &y3)?;
            let y4 = y
                .axpy(hs * a41, &k1)
                .axpy(hs * a42, &k2)
                .axpy(hs * a43, &k3);
            let k4 = f(t + hs * c4, &y4)?;
            let y5 = y
                .axpy(hs * a51, &k1)
                .axpy(hs * a52, &k2)
                .axpy(hs * a53, &k3)
                .axpy(hs * a54, &k4);
            let k5 = f(t + hs * c5, &y5)?;
            let y6 = y
                .axpy(hs * a61, &k1)
                .axpy(hs * a62, &k2)
                .axpy(hs * a63, &k3)
                .axpy(hs * a64, &k4)
                .axpy(hs * a65, &k5);
            let k6 = f(t + hs, &y6)?;
            let y_new = y
                .axpy(hs * b1, &k1)
                .axpy(hs * b3, &k3)
                .axpy(hs * b4, &k4)
                .axpy(hs * b5, &k5)
                .axpy(hs * b6, &k6);
            let k7 = f(t_new, &y_new)?;
            Ok((k3, k4, k5, k6, y_new, k7))
        })();
        let (k3, k4, k5, k6, y_new, k7) = match trial {
            Ok(r) => r,
            Err(e) => {
                if hs * c::<T>(0.25) < h_min {
                    return Err(e);
                }
                stats.rejected += 1;
                h = hs * c::<T>(0.25);
                continue;
            }
        };
        // Error estimate as a state-shaped value: err = h * sum e_i k_i (built on a zero state).
        let zero = y.axpy(-T::one(), &y);
        let err = zero
            .axpy(hs * e1, &k1)
            .axpy(hs * e3, &k3)
            .axpy(hs * e4, &k4)
            .axpy(hs * e5, &k5)
            .axpy(hs * e6, &k6)
            .axpy(hs * e7, &k7);
        let mut acc = (T::zero(), 0usize);
        y.accumulate_error(&err, &y_new, atol, rtol, &mut acc);
        let en = if acc.1 == 0 {
            T::zero()
        } else {
            (acc.0 / c::<T>(acc.1 as f64)).sqrt()
        };
        let finite = crate::real::is_finite(en);
        if finite && en <= T::one() {
            t = t_new;
            y = y_new;
            k1 = k7;
            stats.accepted += 1;
            if after(t, &mut y)? {
                k1 = f(t, &y)?;
            }
            let fac = if en == T::zero() {
                c::<T>(5.0)
            } else {
                (c::<T>(0.9) * en.powf(c::<T>(-0.2)))
                    .min(c::<T>(5.0))
                    .max(c::<T>(0.2))
            };
            if !last {
                h = hs * fac;
            }
            *h_hint = if last { h.max(hs) } else { h };
            if last {
                break;
            }
        } else {
            stats.rejected += 1;
            let fac = if finite {
                (c::<T>(0.9) * en.powf(c::<T>(-0.2))).max(c::<T>(0.1))
            } else {
                c::<T>(0.1)
            };
            h = hs * fac;
            if h < h_min {
                // Cannot meet the tolerance: take the step anyway and let the caller's checks
                // (finiteness, constraints) judge the result.
                t = t_new;
                y = y_new;
                stats.accepted += 1;
                stats.forced += 1;
                after(t, &mut y)?;
                k1 = f(t, &y)?;
                h = h_min * c::<T>(10.0);
            }
        }
    }
    Ok(y)
}
