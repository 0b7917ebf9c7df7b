//! The Dormand-Prince 5(4) embedded pair with error control: the tableau and one trial step
//! ([`Tableau::trial`]), the scaled error norm ([`Tableau::error_norm`]), one controlled
//! attempt ([`attempt`]: the step-size control, work budget and event location that the
//! segment loop ([`integrate`]) and the dense-output step ([`dense::step`]) share).

use super::integrate::{budget_stop, stalled, IntegrationLimit, Segment, StepStats};
use super::locate::{locate, Halt, Probe};
use crate::real::{c, Real};
use crate::state::StateSpace;

pub(crate) mod dense;

/// The method's settings.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Settings<T> {
    pub rtol: T,
    pub atol: T,
    pub max_step: T,
}

/// Dormand & Prince (1980) coefficients.
pub(super) struct Tableau<T> {
    a21: T,
    a3: (T, T),
    a4: (T, T, T),
    a5: (T, T, T, T),
    a6: (T, T, T, T, T),
    /// 5th-order weights (`b2 = 0`, `b7 = 0`).
    b: (T, T, T, T, T),
    /// `e_i = b_i - b*_i` (5th minus 4th order weights).
    e: (T, T, T, T, T, T),
    /// Nodes `c2..c5` (`c6 = c7 = 1`).
    nodes: (T, T, T, T),
}

/// A trial step's stages `k3..k7` and its 5th-order solution.
pub(super) struct Trial<S> {
    pub k3: S,
    pub k4: S,
    pub k5: S,
    pub k6: S,
    pub y_new: S,
    pub k7: S,
}

impl<T: Real> Tableau<T> {
    pub(super) fn new() -> Self {
        Self {
            a21: c(1.0 / 5.0),
            a3: (c(3.0 / 40.0), c(9.0 / 40.0)),
            a4: (c(44.0 / 45.0), c(-56.0 / 15.0), c(32.0 / 9.0)),
            a5: (
                c(19372.0 / 6561.0),
                c(-25360.0 / 2187.0),
                c(64448.0 / 6561.0),
                c(-212.0 / 729.0),
            ),
            a6: (
                c(9017.0 / 3168.0),
                c(-355.0 / 33.0),
                c(46732.0 / 5247.0),
                c(49.0 / 176.0),
                c(-5103.0 / 18656.0),
            ),
            b: (
                c(35.0 / 384.0),
                c(500.0 / 1113.0),
                c(125.0 / 192.0),
                c(-2187.0 / 6784.0),
                c(11.0 / 84.0),
            ),
            e: (
                c(71.0 / 57600.0),
                c(-71.0 / 16695.0),
                c(71.0 / 1920.0),
                c(-17253.0 / 339200.0),
                c(22.0 / 525.0),
                c(-1.0 / 40.0),
            ),
            nodes: (c(0.2), c(0.3), c(0.8), c(8.0 / 9.0)),
        }
    }

    /// One step of length `hs` from `(t, y)` with first stage `k1`, ending at `t_new`.
    pub(super) fn trial<S: StateSpace<T>, E, F: FnMut(T, &S) -> Result<S, E>>(
        &self,
        f: &mut F,
        t: T,
        y: &S,
        k1: &S,
        hs: T,
        t_new: T,
    ) -> Result<Trial<S>, E> {
        let (c2, c3, c4, c5) = self.nodes;
        let (a31, a32) = self.a3;
        let (a41, a42, a43) = self.a4;
        let (a51, a52, a53, a54) = self.a5;
        let (a61, a62, a63, a64, a65) = self.a6;
        let (b1, b3, b4, b5, b6) = self.b;
        // One scratch state holds every stage (a discrete part is copied once, not per stage);
        // each stage is `y + hs a_i1 k1 + ...`, summed left to right as `axpy` chains do.
        let mut ys = y.clone();
        ys.set_axpy(y, hs * self.a21, k1);
        let k2 = f(t + hs * c2, &ys)?;
        ys.set_axpy(y, hs * a31, k1);
        ys.axpy_assign(hs * a32, &k2);
        let k3 = f(t + hs * c3, &ys)?;
        ys.set_axpy(y, hs * a41, k1);
        ys.axpy_assign(hs * a42, &k2);
        ys.axpy_assign(hs * a43, &k3);
        let k4 = f(t + hs * c4, &ys)?;
        ys.set_axpy(y, hs * a51, k1);
        ys.axpy_assign(hs * a52, &k2);
        ys.axpy_assign(hs * a53, &k3);
        ys.axpy_assign(hs * a54, &k4);
        let k5 = f(t + hs * c5, &ys)?;
        ys.set_axpy(y, hs * a61, k1);
        ys.axpy_assign(hs * a62, &k2);
        ys.axpy_assign(hs * a63, &k3);
        ys.axpy_assign(hs * a64, &k4);
        ys.axpy_assign(hs * a65, &k5);
        let k6 = f(t + hs, &ys)?;
        let mut y_new = ys;
        y_new.set_axpy(y, hs * b1, k1);
        y_new.axpy_assign(hs * b3, &k3);
        y_new.axpy_assign(hs * b4, &k4);
        y_new.axpy_assign(hs * b5, &k5);
        y_new.axpy_assign(hs * b6, &k6);
        let k7 = f(t_new, &y_new)?;
        Ok(Trial {
            k3,
            k4,
            k5,
            k6,
            y_new,
            k7,
        })
    }

    /// The scaled RMS norm of the error estimate `err = h sum e_i k_i` of a trial from `y`.
    pub(super) fn error_norm<S: StateSpace<T>>(
        &self,
        y: &S,
        k1: &S,
        tr: &Trial<S>,
        hs: T,
        s: &Settings<T>,
    ) -> T {
        let (e1, e3, e4, e5, e6, e7) = self.e;
        // Built on a zero state, so that it is state-shaped.
        let mut err = y.axpy(-T::one(), y);
        err.axpy_assign(hs * e1, k1);
        err.axpy_assign(hs * e3, &tr.k3);
        err.axpy_assign(hs * e4, &tr.k4);
        err.axpy_assign(hs * e5, &tr.k5);
        err.axpy_assign(hs * e6, &tr.k6);
        err.axpy_assign(hs * e7, &tr.k7);
        let mut acc = (T::zero(), 0usize);
        y.accumulate_error(&err, &tr.y_new, s.atol, s.rtol, &mut acc);
        if acc.1 == 0 {
            T::zero()
        } else {
            (acc.0 / c::<T>(acc.1 as f64)).sqrt()
        }
    }
}

/// The next step over this one after a rejection with error norm `en` (`> 1`, or not finite).
pub(super) fn shrink_factor<T: Real>(en: T, finite: bool) -> T {
    if finite {
        (c::<T>(0.9) * en.powf(c::<T>(-0.2))).max(c::<T>(0.1))
    } else {
        c::<T>(0.1)
    }
}

/// The next step over this one after an acceptance with error norm `en <= 1`: at most 5 times.
pub(super) fn grow_factor<T: Real>(en: T) -> T {
    if en == T::zero() {
        c::<T>(5.0)
    } else {
        (c::<T>(0.9) * en.powf(c::<T>(-0.2)))
            .min(c::<T>(5.0))
            .max(c::<T>(0.2))
    }
}

/// The step of length `s` from `(ts, ys)` (its first stage evaluated again there) and the
/// side-effect-free check of its end: event location's probe (see [`locate`]).
fn probe_step<T, S, E, F, K>(
    tab: &Tableau<T>,
    f: &mut F,
    check: &mut K,
    ts: T,
    ys: &S,
    s: T,
) -> Probe<S, E>
where
    T: Real,
    S: StateSpace<T>,
    F: FnMut(T, &S) -> Result<S, E>,
    K: FnMut(T, &S) -> Result<(), E>,
{
    let k1s = f(ts, ys).map_err(|e| (e, None))?;
    let tr = tab
        .trial(f, ts, ys, &k1s, s, ts + s)
        .map_err(|e| (e, None))?;
    match check(ts + s, &tr.y_new) {
        Ok(()) => Ok(tr.y_new),
        Err(e) => Err((e, Some(tr.y_new))),
    }
}

/// Whether the stage state `ys` is within the state's resolution of the step's start `y`:
/// `ys - y` within `100 eps (atol + |y|)` (an RMS norm scaled like [`Tableau::error_norm`]'s, at
/// most 1), so that no shorter step can move its stages less. Measured on the failing stage's
/// own state, not on `h k1`: a state at rest (`k1 = 0`) has a zero `h k1` at every step length,
/// though its later stages move.
fn within_resolution<T: Real, S: StateSpace<T>>(y: &S, ys: &S, s: &Settings<T>) -> bool {
    let inc = ys.axpy(-T::one(), y);
    let fine = c::<T>(100.0) * T::default_epsilon();
    let mut acc = (T::zero(), 0usize);
    y.accumulate_error(&inc, y, fine * s.atol, fine, &mut acc);
    acc.0 <= c::<T>(acc.1 as f64)
}

/// An accepted step: the trial, its length `hs` and end `t_new` (`last`: the end is
/// `t_limit`), its error norm `en`, and whether it `passed` the error test (`false`: forced at
/// the smallest step, counted in [`StepStats::forced`]). `h` is the caller's to update.
pub(super) struct Accepted<T, S> {
    pub tr: Trial<S>,
    pub hs: T,
    pub t_new: T,
    pub last: bool,
    pub en: T,
    pub passed: bool,
}

/// The attempts of the adaptive loop from `(t, y)` with first stage `k1` and step `h`, not
/// beyond `t_limit`, until one is accepted or the loop stops (the work budget, a step that
/// cannot advance time, or a located event): the step-size control that the segment loop
/// ([`integrate_carrying`]) and the dense step ([`dense::step`]) share.
///
/// A trial stage that cannot be evaluated (a stage state, or the solution, outside the domain)
/// rejects the step and shortens it fourfold; the event is located in the step instead when
/// the step is below `4 h_min`, or when the failing stage's state lies within the state's
/// resolution of `y` ([`within_resolution`]): a path that grazes a wall within an ulp fails
/// its stages there at every step length, and shortening only alternated accepted and
/// rejected steps of ~1e-11 s until the work budget ran out. A stage far from `y` (a long
/// first step from rest overshooting a wall the path never reaches) shortens the step. A
/// step that fails its error test is rejected and shortened by [`shrink_factor`]; below
/// `h_min` it is taken anyway (forced).
#[allow(clippy::too_many_arguments)]
pub(super) fn attempt<T, S, E, F, K>(
    tab: &Tableau<T>,
    seg: &Segment<'_, T>,
    set: &Settings<T>,
    t: T,
    y: &S,
    k1: &S,
    h: &mut T,
    t_limit: T,
    h_min: T,
    stats: &mut StepStats,
    f: &mut F,
    check: &mut K,
) -> Result<Accepted<T, S>, Halt<T, S, E>>
where
    T: Real,
    S: StateSpace<T>,
    E: From<IntegrationLimit>,
    F: FnMut(T, &S) -> Result<S, E>,
    K: FnMut(T, &S) -> Result<(), E>,
{
    loop {
        if let Some(halt) = budget_stop(seg, stats, t, y) {
            return Err(halt);
        }
        let remaining = t_limit - t;
        *h = h.min(set.max_step);
        let last = *h >= remaining;
        let hs = if last { remaining } else { *h };
        if let Some(halt) = stalled(t, hs, y) {
            return Err(halt);
        }
        let t_new = if last { t_limit } else { t + hs };
        // Whether the stage that could not be evaluated lay within the state's resolution of `y`.
        let mut failed_within_resolution = false;
        let trial = {
            let mut staged = |ts: T, ys: &S| {
                let r = f(ts, ys);
                if r.is_err() {
                    failed_within_resolution = within_resolution(y, ys, set);
                }
                r
            };
            tab.trial(&mut staged, t, y, k1, hs, t_new)
        };
        let tr = match trial {
            Ok(r) => r,
            // A stage outside the domain: shorten the step, unless it is already the smallest or
            // the failing stage lay within the state's resolution of `y`, where the event is
            // located in it.
            Err(e) => {
                if !(hs * c::<T>(0.25) < h_min) && !failed_within_resolution {
                    stats.rejected += 1;
                    *h = hs * c::<T>(0.25);
                    continue;
                }
                let probe = |ts: T, ys: &S, s: T| probe_step(tab, f, check, ts, ys, s);
                return Err(locate(seg.event_tol, t, y.clone(), hs, (e, None), probe));
            }
        };
        let en = tab.error_norm(y, k1, &tr, hs, set);
        let finite = crate::real::is_finite(en);
        let passed = finite && en <= T::one();
        if !passed {
            stats.rejected += 1;
            *h = hs * shrink_factor(en, finite);
            if !(*h < h_min) {
                continue;
            }
            // Cannot meet the tolerance: take the step anyway and let the caller's checks
            // (finiteness, constraints) judge the result.
            stats.forced += 1;
            stats
                .first_forced_at
                .get_or_insert_with(|| crate::real::to_f64(t));
        }
        stats.accepted += 1;
        return Ok(Accepted {
            tr,
            hs,
            t_new,
            last,
            en,
            passed,
        });
    }
}

/// Integrates `[t0, t1]` with error control (see
/// [`integrate_segment`](super::integrate::integrate_segment) for the contract). The smallest step is `1e-12` of
/// the segment; a step that fails its error test there is taken anyway and counted in
/// [`StepStats::forced`]; a step that cannot advance time is
/// [`IntegrationLimit::StepSizeTooSmall`].
#[allow(clippy::too_many_arguments)]
pub(crate) fn integrate<T, S, E, F, A, K>(
    seg: &Segment<'_, T>,
    set: Settings<T>,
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
    integrate_carrying(seg, set, t0, t1, y0, None, h_hint, stats, f, after, check).map(|(y, _)| y)
}

/// [`integrate`] with the first stage carried across segments (first-same-as-last):
/// `first`, when given, must be `f(t0, y0)` exactly (the value the previous segment returned,
/// for the state it ended with); it is used instead of evaluating `f` there. Returns the end
/// state and `f` at `(t1, y)` (the last step's 7th stage, or its re-evaluation after a
/// transition; `None` when the loop stopped within the smallest step of `t1`), the next
/// segment's first stage. The same arithmetic as [`integrate`], one evaluation fewer.
#[allow(clippy::too_many_arguments)]
pub(crate) fn integrate_carrying<T, S, E, F, A, K>(
    seg: &Segment<'_, T>,
    set: Settings<T>,
    t0: T,
    t1: T,
    y0: S,
    first: Option<S>,
    h_hint: &mut T,
    stats: &mut StepStats,
    f: &mut F,
    after: &mut A,
    check: &mut K,
) -> Result<(S, Option<S>), Halt<T, S, E>>
where
    T: Real,
    S: StateSpace<T>,
    E: From<IntegrationLimit>,
    F: FnMut(T, &S) -> Result<S, E>,
    A: FnMut(T, &mut S) -> Result<bool, E>,
    K: FnMut(T, &S) -> Result<(), E>,
{
    let tab = Tableau::<T>::new();
    let mut t = t0;
    let mut y = y0;
    let span = t1 - t0;
    let mut h = if *h_hint > T::zero() {
        *h_hint
    } else {
        span.min(set.max_step) * c::<T>(0.1)
    };
    let h_min = span * c::<T>(1e-12);
    let unlocated = |reason, t, state| Halt { reason, t, state };
    let mut k1 = match first {
        Some(k) => k,
        None => match f(t, &y) {
            Ok(k) => k,
            Err(e) => return Err(unlocated(e, t, y)),
        },
    };
    loop {
        if t1 - t <= h_min {
            break;
        }
        let Accepted {
            tr,
            hs,
            t_new,
            last,
            en,
            passed,
        } = attempt(
            &tab, seg, &set, t, &y, &k1, &mut h, t1, h_min, stats, f, check,
        )?;
        let mut y_next = tr.y_new;
        let changed = match after(t_new, &mut y_next) {
            Ok(changed) => changed,
            Err(e) => {
                let probe = |ts: T, ys: &S, s: T| probe_step(&tab, f, check, ts, ys, s);
                return Err(locate(
                    seg.event_tol,
                    t,
                    y.clone(),
                    hs,
                    (e, Some(y_next)),
                    probe,
                ));
            }
        };
        t = t_new;
        y = y_next;
        k1 = tr.k7;
        if !passed {
            k1 = match f(t, &y) {
                Ok(k) => k,
                Err(e) => return Err(unlocated(e, t, y)),
            };
            h = h_min * c::<T>(10.0);
            continue;
        }
        if changed {
            k1 = match f(t, &y) {
                Ok(k) => k,
                Err(e) => return Err(unlocated(e, t, y)),
            };
        }
        if !last {
            h = hs * grow_factor(en);
        }
        *h_hint = if last { h.max(hs) } else { h };
        if last {
            break;
        }
    }
    // A loop that stopped within `h_min` of `t1` ends at `t < t1`: its stage is not `f(t1, y)`.
    Ok((y, (t == t1).then_some(k1)))
}
