//! A certificate for the per-channel leakage composition (PLASMC's optic-flow stage, issue 15):
//! any model (with or without a known drift), any map meeting the map contract, the PI
//! surface, no reference, [`PerChannelLeakageGain`], [`PerChannelSaturation`] and a diagonal
//! `Gamma`. The derivation of its constants is in `docs/per-channel-bound.md`.

use super::{Certificate, ClaimSink, ClaimSpec, FlowPoint};
use asmc_core::real::to_f64;
use asmc_core::{
    validate, ConstraintMap, Controller, ControllerParams, ControllerState, Gain, InputMap,
    InputScaling, Model, ParamError, PerChannelLeakageGain, PerChannelSaturation, PiSurface, Real,
    ZeroReference,
};
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// The per-channel leakage composition: a model `Mo` (its [`Model::known_drift`] is
/// cancelled), a map `Ma`, the PI surface, no reference, [`PerChannelLeakageGain`] and
/// [`PerChannelSaturation`].
pub type PerChannelComposition<T, const N: usize, Mo, Ma> = Controller<
    Mo,
    Ma,
    PiSurface<T, N>,
    ZeroReference,
    PerChannelLeakageGain<T, N>,
    PerChannelSaturation<T, N>,
    ControllerParams<T, N>,
>;

/// What the per-channel certificate assumes of the plant `xdot = a_k(x,t) + alpha(x,t) +
/// beta Phi(x) u`, with `a_k` the model's known drift and `Phi` the model's regressor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PerChannelAssumptions {
    /// `|alpha_k(x, t)| <= alpha_bar` for every channel, state and time (not scaled by `h`).
    pub alpha_bar: f64,
    /// Lower bound of the scalar input gain `beta`.
    pub beta_lo: f64,
    /// Upper bound of `beta`.
    pub beta_hi: f64,
}

/// The constants of the per-channel bound (`docs/per-channel-bound.md`), per channel `k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerChannelConstants<const N: usize> {
    /// The lowest effective input gain `b_lo = c beta_lo` (`c = 1/beta_lo_model` for
    /// [`InputScaling::InverseBetaLo`], `1` for [`InputScaling::Unit`]).
    pub b_lo: f64,
    /// `q = max(|1 - c beta_lo|, |1 - c beta_hi|) + alpha_bar`: `|(1 - b) w_k + alpha_k| <= q r`.
    pub q: f64,
    /// `q* = q / b_lo`, the gain level that dominates the perturbation.
    pub q_star: f64,
    /// `omega_k = min(2 b_lo Gamma_kk, rho_k eta_k)`.
    pub omega: SVector<f64, N>,
    /// `c_k = b_lo rho_k q*^2 / 2`, the forcing outside the layer.
    pub forcing: SVector<f64, N>,
    /// `eta_k`.
    pub eta: SVector<f64, N>,
    /// `rho_k`.
    pub rho: SVector<f64, N>,
    /// The boundary-layer widths `E_k`.
    pub eps: SVector<f64, N>,
}

/// The per-channel certificate, with `V_k = sigma_k^2/2 + b_lo (Kbar_k - q*)^2 / (2 eta_k)`
/// and `V = sum_k V_k`.
///
/// Claims (index: name), each checked channel by channel:
/// 0 `PC.invariance`: `|x_k| < p_k(t)` (the map's bounds) and no clamp at the point (a map
///   without bounds leaves it unevaluated, which fails the verdict: the certificate is for
///   constrained compositions);
/// 1 `PC.gain_positive`: `Kbar_k > 0`;
/// 2 `PC.Vdot.outside_layer`: `V_k' <= -omega_k V_k + c_k` where `|sigma_k| >= E_k`
///   (conditional: a run may never leave the layer);
/// 3 `PC.Vdot.layer_exact`: `V_k' <= -omega_k V_k + c_k + b_lo K_k max(0, |sigma_k| -
///   sigma_k^2/E_k)` everywhere (`K_k = Kbar_k r / J_k`, the gain applied);
/// 4 `PC.gain.a_posteriori`: `Kbar_k(t) <= max(Kbar_k(0), M_k(t)/rho_k)`, `M_k(t)` the largest
///   `r |sigma_k| / J_k` over this run's checked points (trajectory-dependent);
/// 5 `PC.envelope.a_posteriori`: `V_k(t) <= V_k(0) e^{-omega_k t} + c_k(t) (1 -
///   e^{-omega_k t})/omega_k` with `c_k(t) = c_k + b_lo E_k L_k(t)/4`, `L_k(t)` the largest `K_k`
///   at checked points inside the layer (trajectory-dependent);
/// 6 `PC.ultimate.a_posteriori`: `|sigma_k(t)| <= 2 sqrt(c_k(t)/omega_k)` once
///   `V_k(0) e^{-omega_k t} <= c_k(t)/omega_k` (conditional, trajectory-dependent).
///
/// Claims 4-6 read a constant off the run (the running maxima over checked points, which can
/// under-estimate the continuous-time supremum between records), like Theorem 1's a posteriori
/// claims: inside the funnel `r / J_k` is unbounded a priori, so no bound from the case's
/// parameters alone replaces them. Claims 2 and 3 are a priori.
#[derive(Debug, Clone, Copy)]
pub struct PerChannelLeakage<'a, const N: usize, Mo, Ma, T: Real = f64> {
    law: &'a PerChannelComposition<T, N, Mo, Ma>,
    /// The constants.
    pub k: PerChannelConstants<N>,
}

/// The per-channel certificate's claims, indexed as [`PerChannelLeakage`] documents them.
pub const PER_CHANNEL_CLAIMS: [ClaimSpec; 7] = [
    ClaimSpec::new(
        "PC.invariance",
        "|x_k| < p_k(t) for every channel, and no clamp",
    )
    .strict(),
    ClaimSpec::new("PC.gain_positive", "Kbar_k > 0 for every channel").strict(),
    ClaimSpec::new(
        "PC.Vdot.outside_layer",
        "V_k' <= -omega_k V_k + c_k where |sigma_k| >= E_k",
    )
    .pointwise()
    .conditional(0),
    ClaimSpec::new(
        "PC.Vdot.layer_exact",
        "V_k' <= -omega_k V_k + c_k + b_lo K_k max(0, |sigma_k| - sigma_k^2/E_k)",
    )
    .pointwise(),
    ClaimSpec::new(
        "PC.gain.a_posteriori",
        "A POSTERIORI: Kbar_k(t) <= max(Kbar_k(0), M_k(t)/rho_k), M_k(t) = max of r|sigma_k|/J_k at checked points s <= t",
    )
    .bound()
    .a_posteriori(),
    ClaimSpec::new(
        "PC.envelope.a_posteriori",
        "A POSTERIORI: V_k(t) <= V_k(0) exp(-omega_k t) + c_k(t) (1 - exp(-omega_k t))/omega_k, \
         c_k(t) = c_k + b_lo E_k L_k(t)/4, L_k(t) = max K_k at checked points inside the layer",
    )
    .bound()
    .a_posteriori(),
    ClaimSpec::new(
        "PC.ultimate.a_posteriori",
        "A POSTERIORI: |sigma_k| <= 2 sqrt(c_k(t)/omega_k) once V_k(0) exp(-omega_k t) <= c_k(t)/omega_k",
    )
    .bound()
    .a_posteriori()
    .conditional(0),
];

impl<'a, const N: usize, Mo, Ma, T> PerChannelLeakage<'a, N, Mo, Ma, T>
where
    T: Real,
    Mo: Model<T, N>,
    Ma: ConstraintMap<T, N>,
{
    /// The certificate for `law` under the stated assumptions.
    ///
    /// Refused ([`ParamError`] naming the parameter) when the composition or the assumptions
    /// break what the derivation assumes: `Gamma` not diagonal with positive entries, the
    /// surface's `mu` other than `1`, an input map other than `Jacobian`, `alpha_bar < 0`,
    /// `beta_lo <= 0` or `beta_hi < beta_lo`. What it relies on and does not check: the
    /// model's regressor is `Phi` of the plant and `beta` is a scalar in
    /// `[beta_lo, beta_hi]`; the map meets the [`ConstraintMap`] contract with origin `0`.
    ///
    /// ```
    /// use asmc_constraints::ChannelFunnel;
    /// use asmc_core::{Controller, ControllerParams, FnModel, InputScaling, PerChannelLeakageGain, PerChannelSaturation, PiSurface};
    /// use asmc_verify::certificate::{PerChannelAssumptions, PerChannelLeakage};
    /// use nalgebra::{Matrix2, Vector2};
    /// let model = FnModel::new(|_x: &Vector2<f64>| -Matrix2::identity(), |_x: &Vector2<f64>| 0.0, 1.0)?;
    /// let funnel = ChannelFunnel::log_barrier(Vector2::repeat(2.0), Vector2::repeat(0.5), Vector2::repeat(0.5))?;
    /// let law = Controller::builder(model, funnel)
    ///     .surface(PiSurface::new(Vector2::repeat(0.1), 1.0)?)
    ///     .gain(PerChannelLeakageGain::new(Vector2::repeat(0.5), Vector2::repeat(1.0), Vector2::repeat(0.1))?)
    ///     .switching(PerChannelSaturation::new(Vector2::repeat(0.5))?)
    ///     .params(ControllerParams::new().with_gamma(Matrix2::identity()).with_scaling(InputScaling::Unit))
    ///     .build()?;
    /// let a = PerChannelAssumptions { alpha_bar: 0.2, beta_lo: 0.5, beta_hi: 2.0 };
    /// let cert = PerChannelLeakage::new(&law, &a)?;
    /// assert!((cert.k.q - (1.0 + 0.2)).abs() < 1e-15); // max(|1 - 0.5|, |1 - 2|) + 0.2
    /// let bad = PerChannelAssumptions { beta_hi: 0.1, ..a };
    /// assert_eq!(PerChannelLeakage::new(&law, &bad).unwrap_err().name(), "beta_hi");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(
        law: &'a PerChannelComposition<T, N, Mo, Ma>,
        a: &PerChannelAssumptions,
    ) -> Result<Self, ParamError> {
        let p = law.params();
        if p.input_map != InputMap::Jacobian {
            return Err(ParamError::new(
                "input_map",
                format_args!("{:?}", p.input_map),
                "Jacobian (u = c Phi^-1 (J v + ..))",
            ));
        }
        let mut gamma = SVector::<f64, N>::zeros();
        for i in 0..N {
            for j in 0..N {
                let g = to_f64(p.gamma[(i, j)]);
                if i == j {
                    validate::positive_as(
                        &validate::component_name("Gamma", i),
                        g,
                        "> 0 (diagonal)",
                    )?;
                    gamma[i] = g;
                } else if g != 0.0 {
                    return Err(ParamError::new(
                        "Gamma",
                        format_args!("entry ({i}, {j}) = {g}"),
                        "diagonal (the per-channel derivation)",
                    ));
                }
            }
        }
        let mu = to_f64(law.surface().mu());
        if mu != 1.0 {
            return Err(ParamError::new(
                "mu",
                mu,
                "= 1 (the per-channel derivation)",
            ));
        }
        validate::non_negative("alpha_bar", a.alpha_bar)?;
        validate::positive("beta_lo", a.beta_lo)?;
        if !(a.beta_hi >= a.beta_lo) {
            return Err(ParamError::new("beta_hi", a.beta_hi, ">= beta_lo"));
        }
        let c = match p.scaling {
            InputScaling::InverseBetaLo => 1.0 / to_f64(law.model().beta_lo()),
            InputScaling::Unit => 1.0,
        };
        let b_lo = c * a.beta_lo;
        let q = (1.0 - c * a.beta_lo).abs().max((1.0 - c * a.beta_hi).abs()) + a.alpha_bar;
        let q_star = q / b_lo;
        let eta = law.gain().eta().map(to_f64);
        let rho = law.gain().rho().map(to_f64);
        let omega = SVector::from_fn(|k, _| (2.0 * b_lo * gamma[k]).min(rho[k] * eta[k]));
        let forcing = rho.map(|r| b_lo * r * q_star * q_star / 2.0);
        Ok(Self {
            law,
            k: PerChannelConstants {
                b_lo,
                q,
                q_star,
                omega,
                forcing,
                eta,
                rho,
                eps: law.switching().eps().map(to_f64),
            },
        })
    }

    fn channel_v(&self, sigma: &SVector<f64, N>, kbar: &SVector<f64, N>) -> SVector<f64, N> {
        let k = &self.k;
        SVector::from_fn(|i, _| {
            let d = kbar[i] - k.q_star;
            0.5 * sigma[i] * sigma[i] + k.b_lo * d * d / (2.0 * k.eta[i])
        })
    }

    fn channel_v_rate(&self, p: &FlowPoint<'_, N, PerChannelState<T, N>, T>) -> SVector<f64, N> {
        let k = &self.k;
        let sdot = super::controller_sigma_rate(self.law, p);
        let s = p.eval.signals.sigma.map(to_f64);
        let kbar = p.eval.state.gain.map(to_f64);
        let kdot = p.eval.derivative.gain.map(to_f64);
        SVector::from_fn(|i, _| s[i] * sdot[i] + k.b_lo * (kbar[i] - k.q_star) * kdot[i] / k.eta[i])
    }
}

/// The composed controller's state for the per-channel composition.
pub type PerChannelState<T, const N: usize> = ControllerState<SVector<T, N>, (), SVector<T, N>>;

/// The per-channel certificate's memory along one trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerChannelMemory<const N: usize> {
    /// `V_k(0)`.
    pub v0: SVector<f64, N>,
    /// `Kbar_k(0)`.
    pub kbar0: SVector<f64, N>,
    /// `t0`.
    pub t0: f64,
    /// `M_k(t)`: the largest `r |sigma_k| / J_k` so far.
    pub drive_sup: SVector<f64, N>,
    /// `L_k(t)`: the largest `K_k` so far inside the layer.
    pub layer_gain_sup: SVector<f64, N>,
}

fn per_channel<T: Real, const N: usize>(g: &Gain<T, N>) -> SVector<f64, N> {
    match g {
        Gain::PerChannel(k) => k.map(to_f64),
        Gain::Scalar(k) => SVector::repeat(to_f64(*k)),
        Gain::NormProportional(_) => SVector::repeat(f64::NAN),
    }
}

impl<const N: usize, Mo, Ma, T> Certificate<N, T> for PerChannelLeakage<'_, N, Mo, Ma, T>
where
    T: Real,
    Mo: Model<T, N>,
    Ma: ConstraintMap<T, N>,
{
    type State = PerChannelState<T, N>;
    type Memory = PerChannelMemory<N>;

    fn claims(&self) -> &[ClaimSpec] {
        &PER_CHANNEL_CLAIMS
    }

    fn lyapunov(&self, p: &FlowPoint<'_, N, Self::State, T>) -> f64 {
        self.channel_v(
            &p.eval.signals.sigma.map(to_f64),
            &p.eval.state.gain.map(to_f64),
        )
        .sum()
    }

    fn lyapunov_rate(&self, p: &FlowPoint<'_, N, Self::State, T>) -> f64 {
        self.channel_v_rate(p).sum()
    }

    fn start(&self, p: &FlowPoint<'_, N, Self::State, T>) -> PerChannelMemory<N> {
        let kbar = p.eval.state.gain.map(to_f64);
        PerChannelMemory {
            v0: self.channel_v(&p.eval.signals.sigma.map(to_f64), &kbar),
            kbar0: kbar,
            t0: to_f64(p.t),
            drive_sup: SVector::zeros(),
            layer_gain_sup: SVector::zeros(),
        }
    }

    fn check(
        &self,
        p: &FlowPoint<'_, N, Self::State, T>,
        m: &mut PerChannelMemory<N>,
        sink: &mut ClaimSink,
    ) {
        let k = &self.k;
        let g = &p.eval.signals;
        let s = g.sigma.map(to_f64);
        let kbar = p.eval.state.gain.map(to_f64);
        let gain = per_channel(&g.gain);
        let v = self.channel_v(&s, &kbar);
        let vdot = self.channel_v_rate(p);
        let x = p.x.map(to_f64);
        let tau = to_f64(p.t) - m.t0;
        if let Some((lo, hi)) = self.law.map().bounds(p.t) {
            for i in 0..N {
                let (lo, hi) = (to_f64(lo[i]), to_f64(hi[i]));
                // Distance inside the nearer wall, 0 or less when on or outside; a clamp fails.
                let inside = if g.clamped {
                    0.0
                } else {
                    (x[i] - lo).min(hi - x[i])
                };
                sink.check(0, -inside, 0.0);
            }
        }
        for i in 0..N {
            sink.check(1, -kbar[i], 0.0);
            let rhs = -k.omega[i] * v[i] + k.forcing[i];
            let outside = s[i].abs() >= k.eps[i];
            if outside {
                sink.check(2, vdot[i], rhs);
            }
            let layer = if outside {
                0.0
            } else {
                (s[i].abs() - s[i] * s[i] / k.eps[i]).max(0.0)
            };
            sink.check(3, vdot[i], rhs + k.b_lo * gain[i] * layer);
            // r / J_k = K_k / Kbar_k: the drive of Kbar_k' is eta_k r |sigma_k| / J_k.
            m.drive_sup[i] = m.drive_sup[i].max(gain[i] / kbar[i] * s[i].abs());
            sink.check(4, kbar[i], m.kbar0[i].max(m.drive_sup[i] / k.rho[i]));
            if !outside {
                m.layer_gain_sup[i] = m.layer_gain_sup[i].max(gain[i]);
            }
            let c = k.forcing[i] + k.b_lo * k.eps[i] * m.layer_gain_sup[i] / 4.0;
            let decay = (-k.omega[i] * tau).exp();
            if tau > 0.0 {
                sink.check(5, v[i], m.v0[i] * decay + c * (1.0 - decay) / k.omega[i]);
            }
            if m.v0[i] * decay <= c / k.omega[i] {
                sink.check(6, s[i].abs(), 2.0 * (c / k.omega[i]).sqrt());
            }
        }
    }
}
