//! A funnel whose channels have their own performance functions, with the log barrier of
//! PLASMC (issue 15) or the half-scaled one of \[1\]'s template.
use asmc_core::real::{c, is_finite, to_f64};
use asmc_core::validate;
use asmc_core::{ConstraintMap, ControlError, ParamError, Real};
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// The scale of a [`ChannelFunnel`]'s log barrier `zeta = c ln((1 + S)/(1 - S))`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub enum BarrierForm {
    /// `c = 1`: `zeta = ln((1 + S)/(1 - S)) = 2 atanh(S)`, PLASMC's transformation.
    #[default]
    Full,
    /// `c = 1/2`: `zeta = 0.5 ln((1 + S)/(1 - S)) = atanh(S)`, the template of \[1\]: with one
    /// shape for all channels the map is [`FunnelMap::symmetric`](crate::FunnelMap::symmetric).
    Half,
}

impl BarrierForm {
    /// The scale `c` (`1` or `1/2`).
    pub fn scale<T: Real>(self) -> T {
        match self {
            BarrierForm::Full => T::one(),
            BarrierForm::Half => c(0.5),
        }
    }
}

/// A prescribed-performance funnel with one exponential performance function per channel, as
/// a [`ConstraintMap`]:
///
/// ```text
/// p_k(t) = (p0_k - pinf_k) e^{-gamma_k t} + pinf_k,   p_k'(t) = -gamma_k (p0_k - pinf_k) e^{-gamma_k t}
/// -p_k(t) < x_k < p_k(t),   S_k = x_k / p_k,   zeta_k = c ln((1 + S_k)/(1 - S_k))
/// x_k = p_k tanh(zeta_k / (2c)),   J_k = dx_k/dzeta_k = p_k (1 - S_k^2) / (2c)
/// partial x_k / partial t = S_k p_k'                                    (feed-forward)
/// ```
///
/// with `c` the [`BarrierForm`] (`1`: PLASMC's `zeta = ln((1+S)/(1-S))`, whose
/// `G = (e^zeta + 1)^2 / (2 e^zeta p)` is `1/J`). It differs from [`FunnelMap`](crate::FunnelMap)
/// in the shapes: there the channels share one `rho(t)` (scaled per channel), here each has its
/// own `p0`, `pinf` and rate; and in the barrier's scale, which [`FunnelMap`](crate::FunnelMap)
/// fixes at `1/2`. With [`BarrierForm::Half`] and one shape the two maps agree exactly
/// (tested). The walls are symmetric and `zeta(x = 0) = 0`: [`origin`](ConstraintMap::origin)
/// is `0`.
///
/// [`uncertainty_gain`](ConstraintMap::uncertainty_gain) is `g_k = 2 p_k / J_k`, as the
/// symmetric [`FunnelMap`](crate::FunnelMap)'s `(a + b)/J`: `J_k g_k = 2 p_k(t) >= 2 min(p0_k,
/// pinf_k)`, so the perturbation scale of the map contract (rule 6) is
/// `s = 1 / min_k (2 min(p0_k, pinf_k))`.
///
/// Numerics as for [`FunnelMap`](crate::FunnelMap): `ln(1 +- S)` is `ln_1p` away from a wall
/// and the logarithm of the exact gap `p -+ x` near it, the inverse and the Jacobian are formed
/// from `E = e^{-|zeta|/c}` (no `1 - tanh^2` cancellation), so states a few ulps from a wall
/// round-trip. A state on or outside the funnel is [`ControlError::OutsideConstraint`], never a
/// clamp: a clamp is the controller's [`ConstraintPolicy`](asmc_core::ConstraintPolicy), chosen
/// and reported.
///
/// ```
/// use asmc_constraints::{BarrierForm, ChannelFunnel, ConstraintMap};
/// use nalgebra::Vector3;
/// let f = ChannelFunnel::log_barrier(
///     Vector3::new(1.0, 1.0, 0.5), Vector3::new(0.1, 0.1, 0.2), Vector3::new(1.0, 1.0, 0.5))?;
/// let x = Vector3::new(0.3, -0.2, 0.1);
/// let zeta = f.to_unconstrained(&x, 0.0)?;
/// // zeta = ln((1 + S)/(1 - S)), S = x / p0.
/// assert!((zeta[2] - (1.2f64 / 0.8).ln()).abs() < 1e-15);
/// assert!((f.to_constrained(&zeta, 0.0) - x).amax() < 1e-15);
/// assert_eq!(f.form(), BarrierForm::Full);
/// // A bad shape is refused by name.
/// let bad = ChannelFunnel::log_barrier(Vector3::repeat(1.0), Vector3::new(0.1, 0.0, 0.1), Vector3::repeat(1.0));
/// assert_eq!(bad.unwrap_err().name(), "p_inf[1]");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// Serialised as its [`ChannelFunnelSpec`]: deserialising goes through [`ChannelFunnel::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "ChannelFunnelSpec<T, N>", into = "ChannelFunnelSpec<T, N>")
)]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct ChannelFunnel<T: Real, const N: usize> {
    p0: SVector<T, N>,
    p_inf: SVector<T, N>,
    gamma: SVector<T, N>,
    form: BarrierForm,
}

/// The serialised form of a [`ChannelFunnel`], its constructor's arguments.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct ChannelFunnelSpec<T: Real, const N: usize> {
    /// Initial walls `p0_k`.
    pub p0: SVector<T, N>,
    /// Final walls `pinf_k`.
    pub p_inf: SVector<T, N>,
    /// Decay rates `gamma_k >= 0`.
    pub gamma: SVector<T, N>,
    /// The barrier's form (default [`BarrierForm::Full`]).
    #[cfg_attr(feature = "serde", serde(default))]
    pub form: BarrierForm,
}

impl<T: Real, const N: usize> TryFrom<ChannelFunnelSpec<T, N>> for ChannelFunnel<T, N> {
    type Error = ParamError;
    fn try_from(s: ChannelFunnelSpec<T, N>) -> Result<Self, ParamError> {
        ChannelFunnel::new(s.p0, s.p_inf, s.gamma, s.form)
    }
}

impl<T: Real, const N: usize> From<ChannelFunnel<T, N>> for ChannelFunnelSpec<T, N> {
    fn from(f: ChannelFunnel<T, N>) -> Self {
        Self {
            p0: f.p0,
            p_inf: f.p_inf,
            gamma: f.gamma,
            form: f.form,
        }
    }
}

impl<T: Real, const N: usize> ChannelFunnel<T, N> {
    /// The funnel `|x_k| < p_k(t)` with the shapes `(p0_k, pinf_k, gamma_k)` and the barrier
    /// `form`. Requires `p0_k > 0`, `pinf_k > 0` (either may be the larger: a shrinking or a
    /// widening funnel), both at most a quarter of the largest finite number, and
    /// `gamma_k >= 0` (`0`: a constant wall `p0_k`), all finite; the error
    /// names the component (`p0[k]`, `p_inf[k]`, `gamma[k]`).
    ///
    /// ```
    /// use asmc_constraints::{BarrierForm, ChannelFunnel};
    /// use nalgebra::Vector2;
    /// let f = ChannelFunnel::new(Vector2::new(1.0, 2.0), Vector2::new(0.1, 0.5), Vector2::new(0.5, 0.0), BarrierForm::Half)?;
    /// assert_eq!(f.p(0.0), Vector2::new(1.0, 2.0));
    /// assert_eq!(f.p_dot(0.0), Vector2::new(-0.45, 0.0));
    /// let e = ChannelFunnel::new(Vector2::new(1.0, 2.0), Vector2::new(0.1, 0.5), Vector2::new(0.5, -1.0), BarrierForm::Half);
    /// assert_eq!(e.unwrap_err().name(), "gamma[1]");
    /// # Ok::<(), asmc_core::ParamError>(())
    /// ```
    pub fn new(
        p0: SVector<T, N>,
        p_inf: SVector<T, N>,
        gamma: SVector<T, N>,
        form: BarrierForm,
    ) -> Result<Self, ParamError> {
        // The map forms 2 p and 2 p E/(1 + E): 4 p must be finite.
        let largest = T::max_value().unwrap_or_else(T::one) / c(4.0);
        let wall = "> 0 and <= MAX/4 (so that 4 p is finite)";
        for k in 0..N {
            for (name, v) in [("p0", p0[k]), ("p_inf", p_inf[k])] {
                validate::positive_as(&validate::component_name(name, k), v, wall)?;
                if v > largest {
                    return Err(ParamError::new(
                        &*validate::component_name(name, k),
                        to_f64(v),
                        wall,
                    ));
                }
            }
            validate::non_negative_as(&validate::component_name("gamma", k), gamma[k], ">= 0")?;
        }
        Ok(Self {
            p0,
            p_inf,
            gamma,
            form,
        })
    }

    /// [`ChannelFunnel::new`] with PLASMC's log barrier, [`BarrierForm::Full`].
    pub fn log_barrier(
        p0: SVector<T, N>,
        p_inf: SVector<T, N>,
        gamma: SVector<T, N>,
    ) -> Result<Self, ParamError> {
        Self::new(p0, p_inf, gamma, BarrierForm::Full)
    }

    /// The walls `p_k(t) = (p0_k - pinf_k) e^{-gamma_k t} + pinf_k`.
    #[inline]
    pub fn p(&self, t: T) -> SVector<T, N> {
        SVector::from_fn(|k, _| self.p_k(k, t))
    }

    /// Their derivatives `p_k'(t) = -gamma_k (p0_k - pinf_k) e^{-gamma_k t}`.
    #[inline]
    pub fn p_dot(&self, t: T) -> SVector<T, N> {
        SVector::from_fn(|k, _| {
            -self.gamma[k] * (self.p0[k] - self.p_inf[k]) * (-self.gamma[k] * t).exp()
        })
    }

    /// The initial walls `p0`.
    pub fn p0(&self) -> SVector<T, N> {
        self.p0
    }
    /// The final walls `pinf`.
    pub fn p_inf(&self) -> SVector<T, N> {
        self.p_inf
    }
    /// The decay rates `gamma`.
    pub fn gamma(&self) -> SVector<T, N> {
        self.gamma
    }
    /// The barrier's form.
    pub fn form(&self) -> BarrierForm {
        self.form
    }

    /// `p_k(t)` as the convex combination `p0 E + pinf (1 - E)`, `E = e^{-gamma t}`, `1 - E`
    /// by `expm1`: the same function as `(p0 - pinf) E + pinf`, but positive whenever `p0`
    /// and `pinf` are (no cancellation when one is much smaller than the other), and exactly
    /// `p0` at `t = 0`.
    #[inline]
    fn p_k(&self, k: usize, t: T) -> T {
        let x = -self.gamma[k] * t;
        self.p0[k] * x.exp() - self.p_inf[k] * x.exp_m1()
    }

    /// `p_k(t)`, or the typed error if it is not finite and positive (a non-finite `t`).
    #[inline]
    fn p_checked(&self, k: usize, t: T) -> Result<T, ControlError> {
        let p = self.p_k(k, t);
        if is_finite(p) && p > T::zero() {
            Ok(p)
        } else {
            Err(ControlError::NonFinite {
                t: to_f64(t),
                what: "funnel p(t)",
            })
        }
    }

    /// `E = e^{-|zeta|/c}`.
    #[inline]
    fn decay(&self, zeta: T) -> T {
        (-zeta.abs() / self.form.scale::<T>()).exp()
    }
}

impl<T: Real, const N: usize> ConstraintMap<T, N> for ChannelFunnel<T, N> {
    fn to_unconstrained(&self, x: &SVector<T, N>, t: T) -> Result<SVector<T, N>, ControlError> {
        let half = c::<T>(0.5);
        let scale = self.form.scale::<T>();
        let mut zeta = SVector::zeros();
        for k in 0..N {
            let p = self.p_checked(k, t)?;
            let xk = x[k];
            let (lo, hi) = (xk + p, p - xk);
            // `!(> 0)` also catches NaN.
            if !(lo > T::zero() && hi > T::zero()) {
                return Err(ControlError::OutsideConstraint {
                    t: to_f64(t),
                    component: k,
                    value: to_f64(xk),
                    lower: to_f64(-p),
                    upper: to_f64(p),
                });
            }
            // ln(1 + S): ln_1p where 1 + S >= 1/2, else from the exact gap x + p.
            let l1 = if xk >= -half * p {
                (xk / p).ln_1p()
            } else {
                lo.ln() - p.ln()
            };
            // ln(1 - S), likewise.
            let l2 = if xk <= half * p {
                (-xk / p).ln_1p()
            } else {
                hi.ln() - p.ln()
            };
            zeta[k] = scale * (l1 - l2);
        }
        Ok(zeta)
    }

    fn to_constrained(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N> {
        let two = c::<T>(2.0);
        let scale = self.form.scale::<T>();
        SVector::from_fn(|k, _| {
            let p = self.p_k(k, t);
            let s = zeta[k] / scale; // s = ln((1 + S)/(1 - S)), S = tanh(s/2)
            if s > T::one() {
                // x = p - 2 p E/(1 + E), E = e^{-s}: from the upper wall.
                let e = (-s).exp();
                p - two * p * e / (T::one() + e)
            } else if s < -T::one() {
                let e = s.exp();
                two * p * e / (T::one() + e) - p
            } else {
                // x = p (e^s - 1)/(e^s + 1): accurate around the origin.
                let m = s.exp_m1();
                p * m / (two + m)
            }
        })
    }

    fn jacobian(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N> {
        let scale = self.form.scale::<T>();
        SVector::from_fn(|k, _| {
            // dx/dzeta = p (1 - S^2)/(2c) = 2 p E/((1 + E)^2 c), E = e^{-|zeta|/c}.
            let e = self.decay(zeta[k]);
            let d = T::one() + e;
            (self.p_k(k, t) + self.p_k(k, t)) * e / (d * d * scale)
        })
    }

    fn uncertainty_gain(&self, zeta: &SVector<T, N>, _t: T) -> SVector<T, N> {
        let scale = self.form.scale::<T>();
        SVector::from_fn(|k, _| {
            // g = 2 p / J = c (1 + E)^2 / E, E = e^{-|zeta|/c}.
            let e = self.decay(zeta[k]);
            let d = T::one() + e;
            scale * d * d / e
        })
    }

    fn time_derivative(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N> {
        // x = p S(zeta): partial x/partial t = S p' = x p'/p.
        let x = self.to_constrained(zeta, t);
        let (p, p_dot) = (self.p(t), self.p_dot(t));
        SVector::from_fn(|k, _| x[k] / p[k] * p_dot[k])
    }

    fn origin(&self, _t: T) -> SVector<T, N> {
        SVector::zeros()
    }

    fn bounds(&self, t: T) -> Option<(SVector<T, N>, SVector<T, N>)> {
        let p = self.p(t);
        Some((-p, p))
    }
}
