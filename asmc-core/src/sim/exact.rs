//! [`Integrator::ExactFlow`](super::Integrator::ExactFlow) in the sampled loop: each hold
//! interval, split at plant events, is moved by the plant's closed-form flow
//! ([`Plant::exact_flow`]) instead of integrator steps. The monitor is checked at each
//! segment's end only (once per hold without plant events, as RK4 with one step per hold; the
//! default RK4 of four steps per hold checks four times), so an excursion past a wall and back
//! inside one hold is not seen; a crossing found at a segment's end is located by bisection on
//! the flow itself (exact at any time inside it).

use super::integrate::{budget_halt, IntegrationLimit, Segment, StepStats};
use super::locate::{locate, Halt, Probe};
use super::stop::Stop;
use crate::plant::{NoExactFlow, Plant};
use crate::real::{to_f64, Real};

/// The stop for a segment whose flow the plant refused at `t`.
fn refused<T: Real>(t: T, e: NoExactFlow) -> Stop {
    IntegrationLimit::NoExactFlow {
        t: to_f64(t),
        reason: e.reason,
    }
    .into()
}

/// Moves `y` over the plant-side segment `[ta, tb]` by the plant's exact flow, splitting at
/// plant events (taken with [`Plant::on_event`]), checking `check` at every piece's end and
/// locating a stop event inside the piece in which it happens; returns what `check` returned
/// at `tb` (the output there, for the next sample), `None` for an empty segment. On `Err`, the [`Halt`] holds
/// the state and time where the run stops (the located point), and `y` is not meaningful.
///
/// Inlined into the sampled loop's exact-flow hold: what a hold without a stop does (the
/// event query, the budget, one flow, one check) is a few instructions around the plant's
/// calls, and what a stop needs (the halted state's copy, the location with its probes) is
/// out of line in [`budget_exhausted`], [`refused_at`] and [`locate_in_piece`].
#[inline]
pub(crate) fn flow_with_events<T, const N: usize, P, K, X>(
    plant: &P,
    seg: &Segment<'_, T>,
    ta: T,
    tb: T,
    y: &mut P::State,
    stats: &mut StepStats,
    check: &mut K,
) -> Result<Option<X>, Halt<T, P::State, Stop>>
where
    T: Real,
    P: Plant<T, N>,
    K: FnMut(T, &P::State) -> Result<X, Stop>,
{
    let mut t = ta;
    loop {
        let next = plant.next_event(t, y).filter(|&te| te > t && te < tb);
        let seg_end = next.unwrap_or(tb);
        let checked = flow_segment(plant, seg, t, seg_end, y, stats, check)?;
        t = seg_end;
        match next {
            Some(te) => *y = plant.on_event(te, y),
            None => return Ok(checked),
        }
    }
}

/// One piece `[t0, t1]` without events: `y` moved to `t1`, checked there (`check`'s value).
#[inline]
fn flow_segment<T, const N: usize, P, K, X>(
    plant: &P,
    seg: &Segment<'_, T>,
    t0: T,
    t1: T,
    y: &mut P::State,
    stats: &mut StepStats,
    check: &mut K,
) -> Result<Option<X>, Halt<T, P::State, Stop>>
where
    T: Real,
    P: Plant<T, N>,
    K: FnMut(T, &P::State) -> Result<X, Stop>,
{
    if !(t1 > t0) {
        return Ok(None);
    }
    if stats.attempted() >= seg.max_steps {
        return Err(budget_exhausted(stats, t0, y));
    }
    if let Err(e) = plant.exact_flow(t0, t1, y) {
        return Err(refused_at(t0, e, y));
    }
    stats.accepted += 1;
    match check(t1, y) {
        Ok(x) => Ok(Some(x)),
        Err(e) => Err(locate_in_piece(plant, seg, t0, t1, y, e, check)),
    }
}

/// The work budget's stop at `t` (the caller has seen the budget used up).
#[cold]
#[inline(never)]
fn budget_exhausted<T: Real, S: Clone>(stats: &StepStats, t: T, y: &S) -> Halt<T, S, Stop> {
    budget_halt(stats, t, y)
}

/// The stop for a flow the plant refused at `t` (`y` left as it was).
#[cold]
#[inline(never)]
fn refused_at<T: Real, S: Clone>(t: T, e: NoExactFlow, y: &S) -> Halt<T, S, Stop> {
    Halt {
        reason: refused(t, e),
        t,
        state: y.clone(),
    }
}

/// The piece `[t0, t1]` whose end `y` failed `check` with `e`: the event located inside it by
/// bisection on the flow.
#[cold]
#[inline(never)]
fn locate_in_piece<T, const N: usize, P, K, X>(
    plant: &P,
    seg: &Segment<'_, T>,
    t0: T,
    t1: T,
    y: &P::State,
    e: Stop,
    check: &mut K,
) -> Halt<T, P::State, Stop>
where
    T: Real,
    P: Plant<T, N>,
    K: FnMut(T, &P::State) -> Result<X, Stop>,
{
    let failed = (e, Some(y.clone()));
    // Back to the segment's start by the inverse flow (no copy of the state is kept for the
    // rare segment in which an event happens).
    let mut start = y.clone();
    if let Err(e) = plant.exact_flow(t1, t0, &mut start) {
        return Halt {
            reason: refused(t1, e),
            t: t1,
            state: start,
        };
    }
    let probe = |ts: T, ys: &P::State, s: T| -> Probe<P::State, Stop> {
        let mut y_end = ys.clone();
        plant
            .exact_flow(ts, ts + s, &mut y_end)
            .map_err(|e| (refused(ts, e), None))?;
        match check(ts + s, &y_end) {
            Ok(_) => Ok(y_end),
            Err(e) => Err((e, Some(y_end))),
        }
    };
    locate(seg.event_tol, t0, start, t1 - t0, failed, probe)
}
