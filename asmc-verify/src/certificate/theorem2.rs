//! Theorem 2's certificate for any barrier composition (law (21) and the same parts over any
//! model, map meeting the map contract, and surface; `f32` or `f64`): the Lyapunov candidate `W = e^T e/2`
//! with `e = sigma - kappa`, its constants (`eps_t`, `varrho`, `iota`, `Tc`, reading 3's `q*`), the
//! generator's `p* = sup p ||kappa||`, and the claims (barrier, the proof's bound, (26), (27)
//! as printed and with reading 2's correction, `T2.27.reading2`).

use super::{
    check_composition, controller_sigma_rate, Certificate, ClaimSink, ClaimSpec, FlowPoint,
    PerturbationScale,
};
use asmc_core::real::{c, to_f64};
use asmc_core::{
    generator::{GeneratorState, TimeBaseGenerator},
    validate, BarrierGain, ConstraintMap, Controller, ControllerParams, ControllerState, Model,
    ParamError, PiSurface, Real, Reference, SlidingSurface, UnitVector,
};
use serde::{Deserialize, Serialize};

/// Any barrier composition Theorem 2 speaks of: a model `Mo`, a map `Ma`, a sliding surface
/// `S`, the time-base generator (20)/(22), the barrier gain and the unit vector of (21), in the
/// scalar `T`. Theorem 2's assumptions on the parts are those of
/// [`LeakageComposition`](super::LeakageComposition) (Assumption 1, the map contract with a
/// [`PerturbationScale`], `sigma_dot = chi_dot + drift(chi)`).
pub type BarrierComposition<T, const N: usize, Mo, Ma, S> =
    Controller<Mo, Ma, S, TimeBaseGenerator<T>, BarrierGain<T>, UnitVector, ControllerParams<T, N>>;

/// The constants of Theorem 2 for law (21): the barrier gain's `eps_t` and `varrho`, the
/// time-base generator's `iota` and `Tc`, and reading 3's `q*`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Theorem2Constants {
    /// The barrier `eps_t`.
    pub eps_t: f64,
    /// `varrho`.
    pub varrho: f64,
    /// `iota`.
    pub iota: f64,
    /// `Tc`.
    pub tc: f64,
    /// `q*` (reading 3).
    pub q_star: f64,
}

/// Theorem 2's certificate for law (21): `W = 0.5 e^T e`, `Wdot = e^T (sigma_dot - kappa_dot)`.
///
/// Claims: 0 `T2.barrier`: `||e|| < eps_t` always (strict: a point with `||e|| = eps_t`
/// fails, no tolerance); 1 `T2.proof_bound`:
/// `||e|| <= eps_t q~/(varrho + q~)`, `q~ = max(p*, q*)`, `p* = sup p ||kappa||` (computed from
/// the generator along the run's own `kappa(0) = sigma(0)`); 2 `T2.27.reading2`:
/// `||sigma|| <= eps_t + iota/(1+iota) ||sigma(0)||` for `t >= Tc` (reading 2); 3 `T2.27.printed`:
/// the same with `varrho/(1+varrho)` as printed; 4 `T2.26`: `Wdot <= 0` where
/// `||e|| >= eps_t q~/(varrho + q~)`.
///
/// Claims 2 and 3 are conditional on `t >= Tc` and need at least one evaluation
/// ([`ClaimSpec::conditional`]`(1)`): a run that never reaches `Tc` does not establish (27).
/// Claim 4 is conditional with `min_evaluations = 0`: wherever the proof's bound (claim 1)
/// holds strictly, `||e||` stays below (26)'s threshold and (26) is never evaluated; its pass
/// is then vacuous, and reported as [`ClaimOutcome::NotEvaluated`](super::ClaimOutcome).
#[derive(Debug, Clone, Copy)]
pub struct Theorem2<'a, const N: usize, Mo, Ma, T: Real = f64, S = PiSurface<T, N>> {
    law: &'a BarrierComposition<T, N, Mo, Ma, S>,
    /// The constants.
    pub k: Theorem2Constants,
}

/// Theorem 2's claims, indexed as [`Theorem2`] documents them: the barrier, the proof's bound,
/// (27) with reading 2's constant and as printed, and (26).
pub const THEOREM2_CLAIMS: [ClaimSpec; 5] = [
    ClaimSpec::new(
        "T2.barrier",
        "||e|| < eps_t for all t (strict, zero tolerance)",
    )
    .bound()
    .strict(),
    ClaimSpec::new(
        "T2.proof_bound",
        "||e|| <= eps_t q~/(varrho + q~), q~ = max(p*, q*)",
    )
    .bound(),
    ClaimSpec::new(
        "T2.27.reading2",
        "||sigma|| <= eps_t + iota/(1+iota) ||sigma(0)|| for t >= Tc",
    )
    .bound()
    .conditional(1),
    ClaimSpec::new(
        "T2.27.printed",
        "||sigma|| <= eps_t + varrho/(1+varrho) ||sigma(0)|| for t >= Tc (as printed)",
    )
    .bound()
    .conditional(1),
    ClaimSpec::new("T2.26", "Wdot <= 0 where ||e|| >= eps_t q~/(varrho + q~)")
        .pointwise()
        .conditional(0),
];

impl<'a, const N: usize, Mo, Ma, T, S> Theorem2<'a, N, Mo, Ma, T, S>
where
    T: Real,
    Mo: Model<T, N>,
    Ma: ConstraintMap<T, N> + PerturbationScale,
    S: SlidingSurface<T, N>,
{
    /// The certificate for `law` under the stated assumptions.
    ///
    /// Refused ([`ParamError`] naming the parameter) when the composition or the assumptions
    /// break what Theorem 2 assumes: `Gamma` not symmetric positive semi-definite (law (21)
    /// has `Gamma = 0`; the proof's `Wdot` only drops `-e^T Gamma e <= 0`), a scaling other
    /// than `InverseBetaLo` or an input map other than `Jacobian`, `beta_hi < beta_lo`, or
    /// `beta_lo` below the model's.
    ///
    /// ```
    /// use asmc_verify::{case::*, plant::Assumptions, strategy::*, Theorem2};
    /// use proptest::{strategy::{Strategy, ValueTree}, test_runner::TestRunner};
    /// let gains = barrier_gains::<2>(&BarrierGainSpace::moderate());
    /// let mut runner = TestRunner::deterministic();
    /// let case = cases::<2, _>(&CaseSpace::standard(), gains).new_tree(&mut runner).unwrap().current();
    /// let law = law21(&case).unwrap();
    /// let a = case.plant.assumptions();
    /// assert!(Theorem2::new(&law, &a).is_ok());
    /// let low = Assumptions { beta_lo: 0.5 * a.beta_lo, ..a };
    /// assert_eq!(Theorem2::new(&law, &low).unwrap_err().name(), "beta_lo");
    /// ```
    pub fn new(
        law: &'a BarrierComposition<T, N, Mo, Ma, S>,
        a: &crate::plant::Assumptions,
    ) -> Result<Self, ParamError> {
        validate::spsd("Gamma", &law.params().gamma)?;
        check_composition(law.params(), law.model().beta_lo(), a)?;
        let k = Theorem2Constants {
            eps_t: to_f64(law.gain().eps_t()),
            varrho: to_f64(law.gain().varrho()),
            iota: to_f64(law.reference().iota()),
            tc: to_f64(law.reference().tc()),
            q_star: a.q_star(law.map().perturbation_scale()),
        };
        Ok(Self { law, k })
    }

    /// `p* = sup_t p(t) ||kappa(t)||` for `kappa(0) = kappa0`, by integrating the scalar
    /// generator `phi' = -p phi` (RK4, 4000 steps over `[0, horizon]`): valid for either form of `p`.
    pub fn p_star(&self, kappa0: f64, horizon: f64) -> f64 {
        let gen = self.law.reference();
        let p = |t: f64| to_f64(gen.p(c::<T>(t)));
        let n = 4000;
        let h = horizon / n as f64;
        let mut phi = kappa0;
        let mut sup: f64 = 0.0;
        for i in 0..n {
            let t = i as f64 * h;
            sup = sup.max(p(t) * phi);
            let k1 = -p(t) * phi;
            let k2 = -p(t + h / 2.0) * (phi + h / 2.0 * k1);
            let k3 = -p(t + h / 2.0) * (phi + h / 2.0 * k2);
            let k4 = -p(t + h) * (phi + h * k3);
            phi += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        sup.max(p(horizon) * phi)
    }
}

/// Theorem 2's per-trajectory memory: the run's start, `||sigma(0)||` for (27) and `q~` for
/// the proof's bound and (26).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Theorem2Memory {
    /// `t0`.
    pub t0: f64,
    /// `||sigma(0)||`.
    pub sigma0: f64,
    /// `q~ = max(p*, q*)`.
    pub q_tilde: f64,
}

impl<const N: usize, Mo, Ma, T, S> Certificate<N, T> for Theorem2<'_, N, Mo, Ma, T, S>
where
    T: Real,
    Mo: Model<T, N>,
    Ma: ConstraintMap<T, N> + PerturbationScale,
    S: SlidingSurface<T, N>,
{
    type State = ControllerState<S::State, GeneratorState<T, N>, ()>;
    type Memory = Theorem2Memory;

    fn claims(&self) -> &[ClaimSpec] {
        &THEOREM2_CLAIMS
    }
    fn lyapunov(&self, p: &FlowPoint<'_, N, Self::State, T>) -> f64 {
        0.5 * p.eval.signals.e.map(to_f64).norm_squared()
    }
    fn lyapunov_rate(&self, p: &FlowPoint<'_, N, Self::State, T>) -> f64 {
        let sdot = controller_sigma_rate(self.law, p);
        let kdot = self
            .law
            .reference()
            .rate(p.t, &p.eval.state.reference)
            .map(to_f64);
        p.eval.signals.e.map(to_f64).dot(&(sdot - kdot))
    }
    fn start(&self, p: &FlowPoint<'_, N, Self::State, T>) -> Theorem2Memory {
        let s0 = p.eval.signals.sigma.map(to_f64).norm();
        let horizon = 2.0 * self.k.tc;
        let p_star = self.p_star(s0, horizon);
        Theorem2Memory {
            t0: to_f64(p.t),
            sigma0: s0,
            q_tilde: p_star.max(self.k.q_star),
        }
    }
    fn check(
        &self,
        p: &FlowPoint<'_, N, Self::State, T>,
        m: &mut Theorem2Memory,
        sink: &mut ClaimSink,
    ) {
        let k = &self.k;
        let g = &p.eval.signals;
        let en = g.e.map(to_f64).norm();
        sink.check(0, en, k.eps_t);
        let thr = k.eps_t * m.q_tilde / (k.varrho + m.q_tilde);
        sink.check(1, en, thr);
        if to_f64(p.t) - m.t0 >= k.tc {
            let sn = g.sigma.map(to_f64).norm();
            sink.check(2, sn, k.eps_t + k.iota / (1.0 + k.iota) * m.sigma0);
            sink.check(3, sn, k.eps_t + k.varrho / (1.0 + k.varrho) * m.sigma0);
        }
        if en >= thr {
            sink.check(4, self.lyapunov_rate(p), 0.0);
        }
    }
}
