//! Theorem 1's certificate for any leakage composition (laws (9) over the logistic box and
//! (19) over the identity are two; any model, any map meeting the map contract with a
//! [`PerturbationScale`], any sliding surface, `f32` or `f64`):
//! the Lyapunov candidate `V = sigma^T sigma/2 + (Kbar - q*)^2/(2 eta)`, its constants
//! (`omega1`, `Theta`, `varpi`, with reading 3's `q*`), and the claims (17), its envelope and
//! ultimate bound, as printed and with the boundary-layer term of reading 4.

use super::{
    check_composition, controller_sigma_rate, lambda_min, Certificate, ClaimSink, ClaimSpec,
    FlowPoint, PerturbationScale,
};
use asmc_core::real::to_f64;
use asmc_core::{
    gain::LeakageGain, validate, ConstraintMap, Controller, ControllerParams, ControllerState,
    Model, ParamError, PiSurface, Real, Saturation, SlidingSurface, ZeroReference,
};
use serde::{Deserialize, Serialize};

/// The constants of Theorem 1's inequality (17) and its ultimate bound (with reading 3's `q*`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Theorem1Constants {
    /// `q* = alpha* + beta_hi/beta_lo - 1`.
    pub q_star: f64,
    /// `omega1 = min(lambda_min(Gamma), rho/2) / max(1/2, 1/(2 eta))`.
    pub omega1: f64,
    /// The chosen `0 < omega2 < omega1`.
    pub omega2: f64,
    /// `lambda_min(Gamma)`.
    pub lambda_min_gamma: f64,
    /// `eta`.
    pub eta: f64,
    /// `rho`.
    pub rho: f64,
    /// Boundary layer `eps`.
    pub eps: f64,
    /// `Theta = rho q*^2 / (2 (omega1 - omega2))`.
    pub theta: f64,
    /// The printed ultimate bound `varpi = sqrt(rho q*^2 / (omega1 - omega2))`.
    pub varpi: f64,
}

impl Theorem1Constants {
    /// From the gains and `q*`, with `omega2 = omega2_fraction * omega1`.
    pub fn new(
        lambda_min_gamma: f64,
        eta: f64,
        rho: f64,
        eps: f64,
        q_star: f64,
        omega2_fraction: f64,
    ) -> Self {
        let omega1 = lambda_min_gamma.min(rho / 2.0) / (0.5f64).max(1.0 / (2.0 * eta));
        let omega2 = omega2_fraction * omega1;
        let theta = rho * q_star * q_star / (2.0 * (omega1 - omega2));
        Self {
            q_star,
            omega1,
            omega2,
            lambda_min_gamma,
            eta,
            rho,
            eps,
            theta,
            varpi: (2.0 * theta).sqrt(),
        }
    }

    /// The comparison lemma's envelope on (17) with forcing constant `c`:
    /// `V0 e^{-omega1 tau} + c (1 - e^{-omega1 tau})/omega1`, given `decay = e^{-omega1 tau}`
    /// (claims 4 with `c = rho q*^2/2` and 6 with the a posteriori `c(t)`).
    fn envelope(&self, v0: f64, c: f64, decay: f64) -> f64 {
        v0 * decay + c * (1.0 - decay) / self.omega1
    }

    /// The time after which the ultimate bound `||sigma|| <= sqrt(2 theta)` holds:
    /// `T = ln(V0/theta)/omega2` when `V0 > theta`, else `0` (claims 5 with `Theta` and 7 with
    /// `c(t)/(omega1 - omega2)`).
    fn ultimate_time(&self, v0: f64, theta: f64) -> f64 {
        if v0 > theta {
            (v0 / theta).ln() / self.omega2
        } else {
            0.0
        }
    }
}

/// Any leakage composition Theorem 1 speaks of: a model `Mo`, a map `Ma`, a sliding surface
/// `S`, no reference (`kappa = 0`), the leakage gain (9), the saturation `sat(sigma/eps)`, in
/// the scalar `T`.
///
/// Theorem 1's assumptions on the parts, which the certificate relies on and does not check
/// (what it does check is listed at [`Theorem1::new`]):
/// the model satisfies Assumption 1 for the plant (`||alpha|| <= h alpha_bar`,
/// `beta_lo <= beta <= beta_hi`); the map meets the [`ConstraintMap`] contract with a constant
/// origin and its [`PerturbationScale`] (`crate::conformance::check_map` checks both); the
/// surface's `sigma_dot = chi_dot + drift(chi)` (its `drift` is what the controller cancels,
/// as for the PI surface (7)).
pub type LeakageComposition<T, const N: usize, Mo, Ma, S> =
    Controller<Mo, Ma, S, ZeroReference, LeakageGain<T>, Saturation<T>, ControllerParams<T, N>>;

/// Theorem 1's certificate for a leakage composition ([`LeakageComposition`]: law (9) over the
/// logistic box, (19) over the identity, or any model, map and surface meeting its assumptions):
/// `V = 0.5 sigma^T sigma + (Kbar - q*)^2/(2 eta)`,
/// `Vdot = sigma^T sigma_dot + (Kbar - q*) Kbar_dot / eta` evaluated exactly.
///
/// Claims (index: name):
/// 0 `T1.17.printed`: `Vdot <= -omega1 V + rho q*^2/2` everywhere, as printed;
/// 1 `T1.17.outside_layer`: the same where `||sigma|| >= eps` (what the proof shows, reading 4);
/// 2 `T1.17.layer_exact`: `Vdot <= -omega1 V + rho q*^2/2 + Kbar h ||f|| max(0, ||sigma|| - ||sigma||^2/eps)` everywhere;
/// 3 `T1.17.layer_quarter`: the same with `Kbar h ||f|| eps/4` inside the layer;
/// 4 `T1.envelope.printed`: `V(t) <= V0 e^{-omega1 t} + rho q*^2 (1 - e^{-omega1 t})/(2 omega1)` (the comparison lemma on (17));
/// 5 `T1.ultimate.printed`: `||sigma|| <= varpi` for `t >= T = ln(V0/Theta)/omega2`;
/// 6 `T1.envelope.a_posteriori`: claim 4 with `c(t) = rho q*^2/2 + eps M(t)/4` in place
///   of `rho q*^2/2`, `M(t)` the largest `Kbar h ||f||` at this run's checked points `s <= t`
///   inside the layer;
/// 7 `T1.ultimate.a_posteriori`: `||sigma(t)|| <= sqrt(2 c(t)/(omega1 - omega2))` for
///   `t >= ln(V0 (omega1-omega2)/c(t))/omega2`.
///
/// Claims 1, 5 and 7 are conditional ([`ClaimSpec::conditional`] with `min_evaluations = 0`):
/// claim 1 applies only outside the layer, which a run may never leave, and claims 5 and 7
/// only after their ultimate time, which may exceed the horizon. The others apply at every
/// checked point (claims 4 and 6 at every point after `t0`, where the envelopes are identities).
///
/// Claims 6 and 7 are **trajectory-dependent (a posteriori) bounds**, flagged
/// [`ClaimSpec::is_a_posteriori`] and reported with [`ClaimReport::a_posteriori`]: their
/// constant is read off the trajectory they are checked on, so they are not Theorem 1's kind
/// of statement (a bound known before the run) and a pass is weaker evidence than a pass of
/// an a priori bound. They are what the comparison lemma gives on (17) with the layer term,
/// `Vdot <= -omega1 V + rho q*^2/2 + [||sigma|| < eps] Kbar h ||f|| eps/4` (claim 3), once the
/// forcing is bounded by its running maximum on `[0, t]`. No a priori replacement exists from
/// the case's parameters: inside the open box `h ||f||` is unbounded (`g = Psi_zeta^{-1}`
/// grows without bound at the walls, `Omega [chi]^mu` with `chi`, `h = max(alpha0, 1)` with
/// `alpha0`), and (11) only gives `Kbar(t) <= max(Kbar(0), sup_{s<=t} h ||f|| ||sigma|| / rho)`
/// (`Kbar' = eta (h ||f|| ||sigma|| - rho Kbar)` decreases whenever `Kbar` exceeds the
/// running sup over `rho`), which is itself trajectory-dependent through `h ||f||`. The
/// running maximum is taken over the checked (record) points, so between records it can
/// under-estimate the continuous-time sup: a failure of claim 6 or 7 may come from that
/// sampling, a pass cannot come from it being too large.
///
/// [`ClaimReport::a_posteriori`]: super::ClaimReport::a_posteriori
#[derive(Debug, Clone, Copy)]
pub struct Theorem1<'a, const N: usize, Mo, Ma, T: Real = f64, S = PiSurface<T, N>> {
    law: &'a LeakageComposition<T, N, Mo, Ma, S>,
    /// The constants.
    pub k: Theorem1Constants,
}

/// Theorem 1's claims, indexed as [`Theorem1`] documents them: (17) as printed, outside the
/// layer and with the layer term (reading 4), and the envelopes and ultimate bounds.
pub const THEOREM1_CLAIMS: [ClaimSpec; 8] = [
    ClaimSpec::new(
        "T1.17.printed",
        "Vdot <= -omega1 V + rho q*^2/2 (eq. 17, everywhere)",
    ).pointwise(),
    ClaimSpec::new(
        "T1.17.outside_layer",
        "Vdot <= -omega1 V + rho q*^2/2 where ||sigma|| >= eps",
    )
    .pointwise()
    .conditional(0),
    ClaimSpec::new(
        "T1.17.layer_exact",
        "Vdot <= -omega1 V + rho q*^2/2 + Kbar h||f|| max(0, ||sigma|| - ||sigma||^2/eps)",
    ).pointwise(),
    ClaimSpec::new(
        "T1.17.layer_quarter",
        "Vdot <= -omega1 V + rho q*^2/2 + [||sigma|| < eps] Kbar h||f|| eps/4",
    ).pointwise(),
    ClaimSpec::new(
        "T1.envelope.printed",
        "V(t) <= V0 exp(-omega1 t) + rho q*^2 (1 - exp(-omega1 t))/(2 omega1)",
    )
    .bound(),
    ClaimSpec::new(
        "T1.ultimate.printed",
        "||sigma|| <= varpi = sqrt(rho q*^2/(omega1 - omega2)) for t >= ln(V0/Theta)/omega2",
    )
    .bound()
    .conditional(0),
    ClaimSpec::new(
        "T1.envelope.a_posteriori",
        "A POSTERIORI (trajectory-dependent): V(t) <= V0 exp(-omega1 t) + c(t) (1 - exp(-omega1 t))/omega1, \
         c(t) = rho q*^2/2 + eps M(t)/4, M(t) = max of Kbar h||f|| over this run's checked points s <= t with ||sigma(s)|| < eps",
    )
    .bound()
    .a_posteriori(),
    ClaimSpec::new(
        "T1.ultimate.a_posteriori",
        "A POSTERIORI (trajectory-dependent): ||sigma(t)|| <= sqrt(2 c(t)/(omega1 - omega2)) for t >= ln(V0 (omega1 - omega2)/c(t))/omega2, \
         c(t) as in T1.envelope.a_posteriori",
    )
    .bound()
    .a_posteriori()
    .conditional(0),
];

impl<'a, const N: usize, Mo, Ma, T, S> Theorem1<'a, N, Mo, Ma, T, S>
where
    T: Real,
    Mo: Model<T, N>,
    Ma: ConstraintMap<T, N> + PerturbationScale,
    S: SlidingSurface<T, N>,
{
    /// The certificate for `law` under the stated assumptions, with `omega2 = omega1/2`.
    ///
    /// Refused ([`ParamError`] naming the parameter) when the composition or the assumptions
    /// break what Theorem 1 assumes: `Gamma` not positive definite (`omega1 > 0` needs
    /// `lambda_min(Gamma) > 0`), a scaling other than `InverseBetaLo` or an input map other
    /// than `Jacobian`, `beta_hi < beta_lo`, or `beta_lo` below the model's.
    ///
    /// ```
    /// use asmc_verify::{case::*, plant::Assumptions, strategy::*, Theorem1};
    /// use proptest::{strategy::{Strategy, ValueTree}, test_runner::TestRunner};
    /// let gains = leakage_gains::<2>(&LeakageGainSpace::informative());
    /// let mut runner = TestRunner::deterministic();
    /// let case = cases::<2, _>(&CaseSpace::standard(), gains).new_tree(&mut runner).unwrap().current();
    /// let law = law9(&case).unwrap();
    /// let a = case.plant.assumptions();
    /// assert!(Theorem1::new(&law, &a).is_ok());
    /// let wrong = Assumptions { beta_hi: 0.5 * a.beta_lo, ..a };
    /// assert_eq!(Theorem1::new(&law, &wrong).unwrap_err().name(), "beta_hi");
    /// ```
    pub fn new(
        law: &'a LeakageComposition<T, N, Mo, Ma, S>,
        a: &crate::plant::Assumptions,
    ) -> Result<Self, ParamError> {
        Self::with_omega2(law, a, 0.5)
    }
    /// The same with `omega2 = fraction * omega1`, `0 < fraction < 1` (refused otherwise).
    pub fn with_omega2(
        law: &'a LeakageComposition<T, N, Mo, Ma, S>,
        a: &crate::plant::Assumptions,
        fraction: f64,
    ) -> Result<Self, ParamError> {
        validate::spd("Gamma", &law.params().gamma)?;
        check_composition(law.params(), law.model().beta_lo(), a)?;
        validate::in_open("omega2_fraction", fraction, 0.0, 1.0)?;
        let q = a.q_star(law.map().perturbation_scale());
        let k = Theorem1Constants::new(
            lambda_min(&law.params().gamma),
            to_f64(law.gain().eta()),
            to_f64(law.gain().rho()),
            to_f64(law.switching().eps()),
            q,
            fraction,
        );
        Ok(Self { law, k })
    }
}

/// Theorem 1's per-trajectory memory: what the envelopes and ultimate bounds of (17) need of
/// the run so far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Theorem1Memory {
    /// `V(0)`.
    pub v0: f64,
    /// `t0`.
    pub t0: f64,
    /// The largest `Kbar h ||f||` at the checked points so far inside the layer (the
    /// trajectory-dependent constant of claims 6 and 7).
    pub layer_gain_sup: f64,
}

impl<const N: usize, Mo, Ma, T, S> Certificate<N, T> for Theorem1<'_, N, Mo, Ma, T, S>
where
    T: Real,
    Mo: Model<T, N>,
    Ma: ConstraintMap<T, N> + PerturbationScale,
    S: SlidingSurface<T, N>,
{
    type State = ControllerState<S::State, (), T>;
    type Memory = Theorem1Memory;

    fn claims(&self) -> &[ClaimSpec] {
        &THEOREM1_CLAIMS
    }

    fn lyapunov(&self, p: &FlowPoint<'_, N, Self::State, T>) -> f64 {
        let s = p.eval.signals.sigma.map(to_f64);
        let dk = to_f64(p.eval.state.gain) - self.k.q_star;
        0.5 * s.norm_squared() + dk * dk / (2.0 * self.k.eta)
    }

    fn lyapunov_rate(&self, p: &FlowPoint<'_, N, Self::State, T>) -> f64 {
        let sdot = controller_sigma_rate(self.law, p);
        p.eval.signals.sigma.map(to_f64).dot(&sdot)
            + (to_f64(p.eval.state.gain) - self.k.q_star) * to_f64(p.eval.derivative.gain)
                / self.k.eta
    }

    fn start(&self, p: &FlowPoint<'_, N, Self::State, T>) -> Theorem1Memory {
        Theorem1Memory {
            v0: self.lyapunov(p),
            t0: to_f64(p.t),
            layer_gain_sup: 0.0,
        }
    }

    fn check(
        &self,
        p: &FlowPoint<'_, N, Self::State, T>,
        m: &mut Theorem1Memory,
        sink: &mut ClaimSink,
    ) {
        let k = &self.k;
        let g = &p.eval.signals;
        let v = self.lyapunov(p);
        let vdot = self.lyapunov_rate(p);
        let sn = g.sigma.map(to_f64).norm();
        let kbar = to_f64(p.eval.state.gain);
        let c0 = 0.5 * k.rho * k.q_star * k.q_star;
        let rhs = -k.omega1 * v + c0;
        let kh = kbar * to_f64(g.h) * to_f64(g.f_norm);
        let inside = sn < k.eps;
        sink.check(0, vdot, rhs);
        if !inside {
            sink.check(1, vdot, rhs);
        }
        let exact = if inside {
            kh * (sn - sn * sn / k.eps)
        } else {
            0.0
        };
        sink.check(2, vdot, rhs + exact.max(0.0));
        let quarter = if inside { kh * k.eps / 4.0 } else { 0.0 };
        sink.check(3, vdot, rhs + quarter.max(0.0));

        let tau = to_f64(p.t) - m.t0;
        let decay = (-k.omega1 * tau).exp();
        // At tau = 0 the envelopes are equalities: not checked there.
        if tau > 0.0 {
            sink.check(4, v, k.envelope(m.v0, c0, decay));
        }
        if tau >= k.ultimate_time(m.v0, k.theta) {
            sink.check(5, sn, k.varpi);
        }
        if inside {
            m.layer_gain_sup = m.layer_gain_sup.max(kh);
        }
        let c = c0 + k.eps * m.layer_gain_sup / 4.0;
        if tau > 0.0 {
            sink.check(6, v, k.envelope(m.v0, c, decay));
        }
        let theta_c = c / (k.omega1 - k.omega2);
        if tau >= k.ultimate_time(m.v0, theta_c) {
            sink.check(7, sn, (2.0 * theta_c).sqrt());
        }
    }
}
