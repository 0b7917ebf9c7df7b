//! A cascade of two loops: an outer loop whose output is the inner loop's reference
//! ([`Cascade`]), with the reference's rate formed by a stated method ([`ReferenceRate`]:
//! [`DifferenceFilter`], [`AnalyticRate`]).

use super::{Evaluation, ExternalDrift, FeedbackController};
use crate::error::{ControlError, ParamError};
use crate::model::check_finite;
use crate::real::{c, is_finite, to_f64, Real};
use nalgebra::SVector;

/// How a cascade forms the rate `r_dot` of its inner reference `r` at each sample.
pub trait ReferenceRate<T: Real, const N: usize> {
    /// What the method remembers between samples (past values, or nothing).
    type State: Copy + PartialEq + core::fmt::Debug;
    /// The state at the first sample `t0`, where the reference is `r0`.
    fn initial_state(&self, t0: T, r0: &SVector<T, N>) -> Self::State;
    /// `r_dot` at the sample `t` where the reference is `r`, `dt` after the previous sample,
    /// and the state for the next sample.
    fn rate(
        &self,
        t: T,
        r: &SVector<T, N>,
        state: &Self::State,
        dt: T,
    ) -> (SVector<T, N>, Self::State);
    /// The method's lag at the sample period `dt`: for a reference that is a polynomial of
    /// degree two or less in time, `rate(t) = r_dot(t - lag)` (zero for an exact rate).
    fn lag(&self, dt: T) -> T;
}

/// `r_dot` from a filtered difference of the samples of `r`, newest first:
///
/// ```text
/// d_k = (r_k - r_{k-1}) / dt,      r_dot_k = sum_{j=0}^{M-1} w_j d_{k-j},   w_j >= 0, sum w_j = 1
/// lag = (1/2 + sum_j j w_j) dt
/// ```
///
/// Each `d_k` is the exact derivative at `t_k - dt/2` for a quadratic `r`, so the weighted sum
/// is the derivative at `t_k - lag`: the estimate lags the true rate by `lag` (a ramp's rate is
/// exact once the window is filled). Before `M` differences exist the missing ones are zero,
/// and the first sample's difference is zero (the reference's first value is remembered).
/// [`DifferenceFilter::smooth4`] is PLASMC's `smooth4` of the lab's code (weights `0.4, 0.3,
/// 0.2, 0.1` newest first, lag `1.5 dt`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DifferenceFilter<T: Real, const M: usize> {
    weights: [T; M],
}

/// The state of a [`DifferenceFilter`]: the previous reference and the last `M` differences,
/// newest first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DifferenceState<T: Real, const N: usize, const M: usize> {
    /// The reference at the previous sample.
    pub last: SVector<T, N>,
    /// The last `M` differences `d_k`, newest first.
    pub differences: [SVector<T, N>; M],
}

impl<T: Real, const M: usize> DifferenceFilter<T, M> {
    /// The filter with weights `w_j` (newest first): each finite and `>= 0`, at least one of
    /// them (`M >= 1`), summing to one within `1e-9` (the error names `weights[j]` or `sum
    /// of weights`).
    ///
    /// ```
    /// use asmc_core::DifferenceFilter;
    /// let f = DifferenceFilter::new([0.5, 0.5])?;
    /// assert_eq!(f.lag(0.1), 0.1); // (1/2 + 1/2) dt
    /// assert_eq!(DifferenceFilter::new([0.5, 0.6]).unwrap_err().name(), "sum of weights");
    /// assert_eq!(DifferenceFilter::new([1.5, -0.5]).unwrap_err().name(), "weights[1]");
    /// # Ok::<(), asmc_core::ParamError>(())
    /// ```
    pub fn new(weights: [T; M]) -> Result<Self, ParamError> {
        if M == 0 {
            return Err(ParamError::new("weights", 0.0, "at least one weight"));
        }
        let mut sum = T::zero();
        for (j, w) in weights.iter().enumerate() {
            crate::validate::non_negative_as(
                &crate::validate::component_name("weights", j),
                *w,
                ">= 0",
            )?;
            sum += *w;
        }
        if !(is_finite(sum) && (sum - T::one()).abs() <= c(1e-9)) {
            return Err(ParamError::new(
                "sum of weights",
                to_f64(sum),
                "= 1 (within 1e-9)",
            ));
        }
        Ok(Self { weights })
    }
    /// The weights, newest first.
    pub fn weights(&self) -> [T; M] {
        self.weights
    }
    /// The lag `(1/2 + sum_j j w_j) dt` at the sample period `dt`.
    pub fn lag(&self, dt: T) -> T {
        let mut moment = T::zero();
        for (j, w) in self.weights.iter().enumerate() {
            moment += c::<T>(j as f64) * *w;
        }
        (c::<T>(0.5) + moment) * dt
    }
}

impl<T: Real> DifferenceFilter<T, 4> {
    /// PLASMC's `smooth4`: weights `0.4, 0.3, 0.2, 0.1` newest first (the lab's code writes
    /// them oldest first, `0.1 X1 + 0.2 X2 + 0.3 X3 + 0.4 X4`), lag `1.5 dt`.
    ///
    /// ```
    /// let f = asmc_core::DifferenceFilter::<f64, 4>::smooth4();
    /// assert!((f.lag(0.01) - 0.015).abs() < 1e-15);
    /// ```
    pub fn smooth4() -> Self {
        Self {
            weights: [c(0.4), c(0.3), c(0.2), c(0.1)],
        }
    }
}

impl<T: Real, const N: usize, const M: usize> ReferenceRate<T, N> for DifferenceFilter<T, M> {
    type State = DifferenceState<T, N, M>;
    fn initial_state(&self, _t0: T, r0: &SVector<T, N>) -> Self::State {
        DifferenceState {
            last: *r0,
            differences: [SVector::zeros(); M],
        }
    }
    fn rate(
        &self,
        _t: T,
        r: &SVector<T, N>,
        state: &Self::State,
        dt: T,
    ) -> (SVector<T, N>, Self::State) {
        let mut next = *state;
        for j in (1..M).rev() {
            next.differences[j] = state.differences[j - 1];
        }
        next.differences[0] = if dt > T::zero() {
            (r - state.last) / dt
        } else {
            SVector::zeros()
        };
        next.last = *r;
        let mut rate = SVector::zeros();
        for j in 0..M {
            rate += next.differences[j] * self.weights[j];
        }
        (rate, next)
    }
    fn lag(&self, dt: T) -> T {
        DifferenceFilter::lag(self, dt)
    }
}

/// `r_dot` given in closed form as a function of time, `r_dot = f(t)`: for a reference whose
/// law is known analytically (a planned path the outer loop follows, a scheduled setpoint).
/// Lag zero.
///
/// ```
/// use asmc_core::{AnalyticRate, ReferenceRate};
/// use nalgebra::Vector1;
/// let rate = AnalyticRate::new(|t: f64| Vector1::new(2.0 * t));
/// let s = rate.initial_state(0.0, &Vector1::zeros());
/// assert_eq!(rate.rate(1.5, &Vector1::new(2.25), &s, 0.1).0, Vector1::new(3.0));
/// ```
#[derive(Clone, Copy)]
pub struct AnalyticRate<F> {
    rate: F,
}

impl<F> AnalyticRate<F> {
    /// The rate `f(t)`.
    pub fn new(rate: F) -> Self {
        Self { rate }
    }
}

impl<F> core::fmt::Debug for AnalyticRate<F> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("AnalyticRate").finish_non_exhaustive()
    }
}

impl<T: Real, const N: usize, F: Fn(T) -> SVector<T, N>> ReferenceRate<T, N> for AnalyticRate<F> {
    type State = ();
    fn initial_state(&self, _t0: T, _r0: &SVector<T, N>) {}
    fn rate(&self, t: T, _r: &SVector<T, N>, _state: &(), _dt: T) -> (SVector<T, N>, ()) {
        ((self.rate)(t), ())
    }
    fn lag(&self, _dt: T) -> T {
        T::zero()
    }
}

/// A cascade of two sampled loops: the outer loop's command, through a link, is the inner
/// loop's reference.
///
/// ```text
/// outer:  u_o = outer(t, y_o)                       (any FeedbackController over y_o in R^NO)
/// link:   r = link(t, u_o, y_i)                     (the inner reference, in R^NI)
/// rate:   r_dot by the ReferenceRate                (a filtered difference, or analytic)
/// inner:  x_i = y_i - r,  u = inner(t, x_i) with the external known drift d - r_dot
/// ```
///
/// The inner controller works on the tracking error `x_i = y_i - r`: its model describes
/// `x_i_dot = y_i_dot - r_dot`, so the reference's motion is a known drift `-r_dot` in its
/// coordinates, cancelled through [`ExternalDrift`] with any other known drift `d` the caller
/// gives (a drift of the inner plant that depends on signals outside `x_i`); the inner's
/// constraint map (a funnel on the tracking error) sees `x_i`. The outer loop sees its own
/// measurement `y_o`; its command `u_o` (in PLASMC, the image-error stage's desired rate) is
/// mapped by the link, which may read the inner measurement too (PLASMC adds the rotational
/// flow to form the desired optic flow). Both controllers step once per sample with the same
/// period (forward-Euler states, as [`FeedbackController::step`]); `r_dot` lags the true rate
/// by the method's [`lag`](ReferenceRate::lag).
///
/// ```
/// use asmc_constraints::IdentityMap;
/// use asmc_core::{Cascade, ConstantGain, Controller, DifferenceFilter, FnModel, InputScaling, Linear, PlainSurface};
/// use asmc_core::ControllerParams;
/// use nalgebra::{Matrix1, Vector1};
/// let model = FnModel::new(|_x: &Vector1<f64>| Matrix1::identity(), |_x: &Vector1<f64>| 0.0, 1.0)?;
/// let p_loop = |k: f64| Controller::builder(model, IdentityMap)
///     .surface(PlainSurface)
///     .gain(ConstantGain::new(Vector1::new(k)).unwrap())
///     .switching(Linear)
///     .params(ControllerParams::new().with_scaling(InputScaling::Unit))
///     .build();
/// // Position loop (outer) commanding a velocity loop (inner): p' = v, v' = u.
/// let cascade = Cascade::new(p_loop(1.0)?, p_loop(10.0)?, |_t: f64, u_o: &Vector1<f64>, _y: &Vector1<f64>| *u_o,
///     DifferenceFilter::<f64, 4>::smooth4());
/// let (mut p, mut v, dt) = (Vector1::new(0.5), Vector1::zeros(), 0.01);
/// let mut s = cascade.initial_state(0.0, &p, &v)?;
/// for k in 0..1000 {
///     let st = cascade.step(k as f64 * dt, &p, &v, &Vector1::zeros(), &s, dt)?;
///     p += v * dt;
///     v += st.inner.u * dt;
///     s = st.next;
/// }
/// assert!(p[0].abs() < 0.01);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Cascade<O, I, L, D> {
    outer: O,
    inner: I,
    link: L,
    rate: D,
}

/// The state of a [`Cascade`]: the outer and inner controllers' and the rate method's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CascadeState<OS, IS, DS> {
    /// The outer controller's state.
    pub outer: OS,
    /// The inner controller's state.
    pub inner: IS,
    /// The rate method's state.
    pub rate: DS,
}

/// One sample of a [`Cascade`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CascadeStep<T: Real, const NO: usize, const NI: usize, OS, IS, DS> {
    /// The outer controller's evaluation (its `u` is the outer command `u_o`).
    pub outer: Evaluation<T, NO, OS>,
    /// The inner reference `r = link(t, u_o, y_i)`.
    pub reference: SVector<T, NI>,
    /// Its rate `r_dot` as the rate method formed it.
    pub reference_rate: SVector<T, NI>,
    /// The inner controller's evaluation at `x_i = y_i - r` (its `u` is the plant's command).
    pub inner: Evaluation<T, NI, IS>,
    /// The state for the next sample.
    pub next: CascadeState<OS, IS, DS>,
}

impl<O, I, L, D> Cascade<O, I, L, D> {
    /// The cascade of `outer` into `inner` through `link(t, u_o, y_i) -> r`, with `r_dot` by
    /// `rate`. The parts are validated where they are built; nothing more to check.
    pub fn new(outer: O, inner: I, link: L, rate: D) -> Self {
        Self {
            outer,
            inner,
            link,
            rate,
        }
    }
    /// The outer controller.
    pub fn outer(&self) -> &O {
        &self.outer
    }
    /// The inner controller.
    pub fn inner(&self) -> &I {
        &self.inner
    }
    /// The rate method.
    pub fn rate(&self) -> &D {
        &self.rate
    }
}

/// The state type of a cascade.
pub type CascadeStateOf<O, I, D, T, const NO: usize, const NI: usize> = CascadeState<
    <O as FeedbackController<T, NO>>::State,
    <I as FeedbackController<T, NI>>::State,
    <D as ReferenceRate<T, NI>>::State,
>;

/// One sample's result of a cascade.
pub type CascadeStepOf<O, I, D, T, const NO: usize, const NI: usize> = CascadeStep<
    T,
    NO,
    NI,
    <O as FeedbackController<T, NO>>::State,
    <I as FeedbackController<T, NI>>::State,
    <D as ReferenceRate<T, NI>>::State,
>;

impl<O, I, L, D> Cascade<O, I, L, D> {
    /// The state at `t0` for the first measurements: the outer controller's, the inner
    /// reference `r0` from the outer command at `t0` (evaluated once, its state kept), the
    /// inner controller's at `y_i - r0` and the rate method's at `r0`.
    ///
    /// `r0` comes from the outer controller's continuous-time evaluation
    /// ([`FeedbackController::evaluate`], the gain context's `dt = 0`), the first
    /// [`step`](Cascade::step)'s reference from its sampled one: for an outer law whose command
    /// reads `dt` the two can differ at `t0`, and the rate method's first difference is then
    /// not zero. asmc's laws do not read `dt` in their command.
    #[allow(clippy::type_complexity)]
    pub fn initial_state<T: Real, const NO: usize, const NI: usize>(
        &self,
        t0: T,
        y_outer: &SVector<T, NO>,
        y_inner: &SVector<T, NI>,
    ) -> Result<CascadeStateOf<O, I, D, T, NO, NI>, ControlError>
    where
        O: FeedbackController<T, NO>,
        I: ExternalDrift<T, NI>,
        L: Fn(T, &SVector<T, NO>, &SVector<T, NI>) -> SVector<T, NI>,
        D: ReferenceRate<T, NI>,
    {
        let outer = self.outer.initial_state(t0, y_outer)?;
        let u_o = self.outer.evaluate(t0, y_outer, &outer)?.u;
        let r0 = (self.link)(t0, &u_o, y_inner);
        check_finite(t0, &r0, "cascade reference r")?;
        Ok(CascadeState {
            outer,
            inner: self.inner.initial_state(t0, &(y_inner - r0))?,
            rate: self.rate.initial_state(t0, &r0),
        })
    }

    /// One sample at `t` with period `dt`: the outer step, the reference and its rate, the
    /// inner step at `x_i = y_i - r` with the external known drift `drift - r_dot`. The
    /// refusals are the controllers' ([`FeedbackController::step`]); a non-finite reference or
    /// rate is [`ControlError::NonFinite`].
    #[allow(clippy::type_complexity, clippy::too_many_arguments)]
    pub fn step<T: Real, const NO: usize, const NI: usize>(
        &self,
        t: T,
        y_outer: &SVector<T, NO>,
        y_inner: &SVector<T, NI>,
        drift: &SVector<T, NI>,
        state: &CascadeStateOf<O, I, D, T, NO, NI>,
        dt: T,
    ) -> Result<CascadeStepOf<O, I, D, T, NO, NI>, ControlError>
    where
        O: FeedbackController<T, NO>,
        I: ExternalDrift<T, NI>,
        L: Fn(T, &SVector<T, NO>, &SVector<T, NI>) -> SVector<T, NI>,
        D: ReferenceRate<T, NI>,
    {
        let (outer, next_outer) = self.outer.step(t, y_outer, &state.outer, dt)?;
        let reference = (self.link)(t, &outer.u, y_inner);
        check_finite(t, &reference, "cascade reference r")?;
        let (reference_rate, next_rate) = self.rate.rate(t, &reference, &state.rate, dt);
        check_finite(t, &reference_rate, "cascade reference rate r_dot")?;
        let (inner, next_inner) = self.inner.step_with_drift(
            t,
            &(y_inner - reference),
            &state.inner,
            &(drift - reference_rate),
            dt,
        )?;
        Ok(CascadeStep {
            outer,
            reference,
            reference_rate,
            inner,
            next: CascadeState {
                outer: next_outer,
                inner: next_inner,
                rate: next_rate,
            },
        })
    }
}
