//! Dense output of the Dormand-Prince pair: one adaptive step not cut at record instants
//! ([`step`]), and the pair's continuous extension over an accepted step ([`DenseStep::at`]),
//! the 4th-order interpolant of Hairer, Norsett and Wanner (Solving Ordinary Differential
//! Equations I, 2nd ed., II.6, "dense output" of DOPRI5):
//!
//! ```text
//! y(t0 + th h) = y0 + th^2 (3 - 2 th) (y1 - y0)
//!              + h [th (1 - th)^2 k1 - th^2 (1 - th) k7 + th^2 (1 - th)^2 sum_i d_i k_i]
//! ```
//!
//! (the cubic Hermite interpolant of `y0, k1, y1, k7` plus the 4th-order correction), with
//! `d1 = -12715105075/11282082432`, `d3 = 87487479700/32700410799`,
//! `d4 = -10690763975/1880347072`, `d5 = 701980252875/199316789632`,
//! `d6 = -1453857185/822651844`, `d7 = 69997945/29380423` (`d2 = 0`). It is exact at the step's
//! ends (`y0` and `y1` themselves are returned there) and its slope there is `k1` and `k7`.

use super::{attempt, grow_factor, Accepted, Settings, Tableau};
use crate::real::{c, Real};
use crate::sim::integrate::{IntegrationLimit, Segment, StepStats};
use crate::sim::locate::Halt;
use crate::state::StateSpace;

/// An accepted step `[t0, t0 + h]` with what its continuous extension needs.
#[derive(Debug, Clone)]
pub(crate) struct DenseStep<T, S> {
    /// Start.
    pub t0: T,
    /// Length.
    pub h: T,
    /// The end, `t0 + h` as the step computed it (the instant it was aimed at, exactly).
    pub t1: T,
    /// State at the start.
    pub y0: S,
    /// State at the end.
    pub y1: S,
    /// Stages `k1, k3, k4, k5, k6, k7` (`k2` has no weight in the extension; `k7 = f(t1, y1)`).
    pub k: [S; 6],
}

impl<T: Real, S: StateSpace<T>> DenseStep<T, S> {
    /// The interpolated state at `t` in `[t0, t1]`: `y0` at `t0` and `y1` at `t1` exactly.
    pub fn at(&self, t: T) -> S {
        if t == self.t0 {
            return self.y0.clone();
        }
        if t == self.t1 {
            return self.y1.clone();
        }
        let th = (t - self.t0) / self.h;
        let th1 = T::one() - th;
        let th2 = th * th;
        let hermite = th2 * (c::<T>(3.0) - c::<T>(2.0) * th);
        let corr = self.h * th2 * th1 * th1;
        let d = [
            c::<T>(-12715105075.0 / 11282082432.0),
            c::<T>(87487479700.0 / 32700410799.0),
            c::<T>(-10690763975.0 / 1880347072.0),
            c::<T>(701980252875.0 / 199316789632.0),
            c::<T>(-1453857185.0 / 822651844.0),
            c::<T>(69997945.0 / 29380423.0),
        ];
        let mut y = self.y0.clone();
        // y1 - y0 on the continuous part (the discrete part is y1's, not read).
        let diff = self.y1.axpy(-T::one(), &self.y0);
        y.axpy_assign(hermite, &diff);
        y.axpy_assign(self.h * th * th1 * th1 + corr * d[0], &self.k[0]);
        for (di, ki) in d[1..5].iter().zip(&self.k[1..5]) {
            y.axpy_assign(corr * *di, ki);
        }
        y.axpy_assign(-self.h * th2 * th1 + corr * d[5], &self.k[5]);
        y
    }
}

/// One accepted Dormand-Prince step from `(t, y)` with first stage `k1 = f(t, y)`, of the
/// controlled length `h` (updated for the next step, as the segment loop updates it) but not
/// beyond `t_limit`, with the segment loop's rules (the one step control, [`attempt`]): a
/// trial stage that fails rejects and shortens the step, and near `h_min` or below the state's
/// resolution is located as an event; a step that fails its error test at `h_min` is forced;
/// the work budget and a step that cannot advance time stop.
/// `check(t, y)` is the side-effect-free test of a point that event location probes with; the
/// step's end needs none beyond its last stage (`f` checks what it evaluates), so this is for
/// a controller without discrete transitions: nothing is taken after the step.
#[allow(clippy::too_many_arguments)]
pub(crate) fn step<T, S, E, F, K>(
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
) -> Result<DenseStep<T, S>, Halt<T, S, E>>
where
    T: Real,
    S: StateSpace<T>,
    E: From<IntegrationLimit>,
    F: FnMut(T, &S) -> Result<S, E>,
    K: FnMut(T, &S) -> Result<(), E>,
{
    let tab = Tableau::<T>::new();
    let Accepted {
        tr,
        hs,
        t_new,
        last,
        en,
        passed,
    } = attempt(&tab, seg, set, t, y, k1, h, t_limit, h_min, stats, f, check)?;
    // The end point was checked by the last stage, `k7 = f(t_new, y_new)`, which evaluates
    // the plant's output, the monitor and the law there (a law without transitions has
    // nothing else to take).
    *h = if !passed {
        h_min * c::<T>(10.0)
    } else if last {
        h.max(hs)
    } else {
        hs * grow_factor(en)
    };
    Ok(DenseStep {
        t0: t,
        h: hs,
        t1: t_new,
        y0: y.clone(),
        y1: tr.y_new,
        k: [k1.clone(), tr.k3, tr.k4, tr.k5, tr.k6, tr.k7],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::integrate::Integrator;
    use nalgebra::{Vector1, Vector2};

    /// One step of exactly `h` from `(t0, y0)` (tolerances too loose to reject it).
    fn one_step<S: StateSpace<f64>>(
        f: &mut impl FnMut(f64, &S) -> Result<S, IntegrationLimit>,
        t0: f64,
        y0: S,
        h: f64,
    ) -> DenseStep<f64, S> {
        let method = Integrator::Dopri5 {
            rtol: 1e9,
            atol: 1e9,
            max_step: h,
        };
        let seg = Segment {
            method: &method,
            max_steps: 10,
            event_tol: None,
        };
        let set = Settings {
            rtol: 1e9,
            atol: 1e9,
            max_step: h,
        };
        let k1 = f(t0, &y0).unwrap();
        let mut hh = h;
        let mut stats = StepStats::default();
        let step = step(
            &seg,
            &set,
            t0,
            &y0,
            &k1,
            &mut hh,
            t0 + h,
            h * 1e-12,
            &mut stats,
            f,
            &mut |_, _: &S| Ok(()),
        )
        .unwrap();
        assert_eq!((stats.accepted, stats.rejected), (1, 0));
        assert_eq!((step.t0, step.t1, step.h), (t0, t0 + h, h));
        step
    }

    /// `y' = 4 t^3`: the solution `t^4` is a polynomial of degree 4, which a 4th-order
    /// extension reproduces to rounding everywhere in the step.
    #[test]
    fn quartic_solution_is_reproduced_inside_the_step() {
        let mut f = |t: f64, _y: &Vector1<f64>| Ok(Vector1::new(4.0 * t * t * t));
        let (t0, h) = (0.3, 0.5);
        let s = one_step(&mut f, t0, Vector1::new(t0.powi(4)), h);
        for i in 0..=20 {
            let t = t0 + h * f64::from(i) / 20.0;
            let got = s.at(t)[0];
            assert!(
                (got - t.powi(4)).abs() < 1e-15,
                "t = {t}: {got} vs {}",
                t.powi(4)
            );
        }
    }

    /// On the harmonic oscillator the interpolant is exact at the step's ends (the step's own
    /// states) and its error inside shrinks as `h^5` (order 4): halving `h` divides it by
    /// about 32.
    #[test]
    fn harmonic_interpolant_has_order_four_and_exact_ends() {
        let mut f = |_t: f64, y: &Vector2<f64>| Ok(Vector2::new(y[1], -y[0]));
        let exact = |t: f64| Vector2::new(t.cos(), -t.sin());
        let worst = |h: f64, f: &mut dyn FnMut(f64, &Vector2<f64>) -> _| {
            let mut g = |t: f64, y: &Vector2<f64>| f(t, y);
            let s = one_step(&mut g, 0.0, exact(0.0), h);
            assert_eq!(s.at(0.0), s.y0);
            assert_eq!(s.at(h), s.y1);
            (1..10)
                .map(|i| {
                    let t = h * f64::from(i) / 10.0;
                    (s.at(t) - exact(t)).norm()
                })
                .fold(0.0, f64::max)
        };
        let errors: Vec<f64> = [0.8, 0.4, 0.2, 0.1]
            .iter()
            .map(|&h| worst(h, &mut f))
            .collect();
        for w in errors.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(
                (4.6..5.6).contains(&order),
                "local error ratio 2^{order} (errors {errors:?})"
            );
        }
        // The cubic Hermite part alone would be third order (local error h^4): the correction
        // term is what makes it fourth.
        assert!(errors[3] < 1e-8, "{errors:?}");
    }
}
