//! Time-varying prescribed-performance funnels: the constraint map of the comparison designs
//! \[1\] (PPC) and \[31\] (adaptive PI with performance constraints), see
//! `docs/reconstructions.md`.
use asmc_core::real::{c, is_finite, to_f64};
use asmc_core::validate;
use asmc_core::{ConstraintMap, ControlError, ParamError, Real};
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// A prescribed-performance funnel with asymmetric walls, as a [`ConstraintMap`]:
///
/// ```text
/// rho(t) = (rho(0) - rho_inf) e^{-l t} + rho_inf                       (performance function)
/// -a_k(t) < x_k < b_k(t),   a_k(t) = c_lo_k rho(t),   b_k(t) = c_up_k rho(t)
/// eps_k = 0.5 ln((1 + x_k/a_k) / (1 - x_k/b_k))                         (transformed error)
/// ```
///
/// This is the template of \[1\] (`xi = e/rho`, `eps = 0.5 ln((1+xi)/(1-xi))`) in its asymmetric
/// field-of-view form (`eps = ln((1 + e/rho_lo)/(1 - e/rho_up))` in the references). The factor
/// `0.5` is kept so that the symmetric case `a = b = rho` is *exactly* \[1\]'s template and its
/// gradient `Q = d eps/dx = q/rho`, `q = 1/((1+xi)(1-xi))`; without it every gain would act at
/// twice the scale. Near the origin `eps ~ x / rho_h`, `rho_h = 2ab/(a+b)` (harmonic mean of
/// the walls), and `eps(x = 0) = 0` for all `t`, so [`origin`](ConstraintMap::origin) is `0`.
///
/// The walls share one shape `rho(t)`; the asymmetry is in the scales `c_lo`, `c_up`. With
/// [`FunnelMap::from_box`] the scales come from the field-of-view box `delta1 < x < delta2`:
/// `c_lo = -delta1/rho(0)`, `c_up = delta2/rho(0)`, so the funnel *is* the box at `t = 0` and
/// shrinks to `rho_inf/rho(0)` of it (this is the reading used for \[1\] and \[31\] in Table 1;
/// the paper prints `rho_inf`, `l` and `eta_0`, `eta_inf`, `a_0` but not the walls).
///
/// Because `x(eps, t)` is homogeneous of degree one in `(a, b)` and both scale with `rho`,
/// `partial x/partial t = (rho_dot/rho) x = -l (1 - rho_inf/rho) x` exactly.
///
/// At fixed `t` the map is the logistic box (4)-(5) on `(-a, b)` with `zeta = 2 eps + ln(a/b)`;
/// [`uncertainty_gain`](ConstraintMap::uncertainty_gain) is its analogue in `eps`
/// coordinates, `g = (a + b)/J`: the coefficient of the width-normalised perturbation
/// `alpha/(a+b)` in `eps_dot = J^{-1}(xdot - partial x/partial t)`.
///
/// Numerics, as for [`LogisticBox`](crate::LogisticBox): `ln(1 + x/a)` is `ln_1p(x/a)` away
/// from the lower wall and `ln(x + a) - ln(a)` near it (no logarithm of a ratio that can
/// underflow, no cancellation in `1 + x/a`), and likewise at the upper wall; the inverse is
/// formed from the nearer wall for `|eps| > 1/2` and with `exp_m1` around the origin, so states
/// a few ulps from a wall round-trip. A state on or outside the funnel is
/// [`ControlError::OutsideConstraint`], never a clamp (unlike the public MATLAB PPC codes,
/// which clamp `xi` to `+-0.999`).
///
/// ```
/// use asmc_constraints::{ConstraintMap, FunnelMap};
/// use nalgebra::Vector2;
/// // The paper's field-of-view box, shrinking to 10 % of itself at rate l = 0.2 ([1]).
/// let f = FunnelMap::from_box(
///     Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11), 1.0, 0.1, 0.2).unwrap();
/// let x = Vector2::new(0.1, -0.2);
/// let eps = f.to_unconstrained(&x, 0.0).unwrap();
/// assert!((f.to_constrained(&eps, 0.0) - x).amax() < 1e-15);
/// assert_eq!(f.origin(3.0), Vector2::zeros());
/// // At t = 30 s the upper v wall is 0.11 * (0.9 e^{-6} + 0.1) = 0.01125: x is outside.
/// assert!(f.to_unconstrained(&x, 30.0).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "FunnelSpec<T, N>", into = "FunnelSpec<T, N>")
)]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct FunnelMap<T: Real, const N: usize> {
    c_lo: SVector<T, N>,
    c_up: SVector<T, N>,
    rho0: T,
    rho_inf: T,
    l: T,
}

/// The serialised form of a [`FunnelMap`]: deserialising goes through [`FunnelMap::new`], so
/// a stored funnel is validated like a constructed one.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct FunnelSpec<T: Real, const N: usize> {
    /// Lower-wall scales `c_lo > 0`: the lower wall is `-c_lo rho(t)`.
    pub lower_scale: SVector<T, N>,
    /// Upper-wall scales `c_up > 0`: the upper wall is `c_up rho(t)`.
    pub upper_scale: SVector<T, N>,
    /// `rho(0) >= rho_inf`.
    pub rho0: T,
    /// `rho_inf > 0`.
    pub rho_inf: T,
    /// Decay rate `l >= 0`.
    pub l: T,
}

impl<T: Real, const N: usize> TryFrom<FunnelSpec<T, N>> for FunnelMap<T, N> {
    type Error = ParamError;
    fn try_from(s: FunnelSpec<T, N>) -> Result<Self, ParamError> {
        FunnelMap::new(s.lower_scale, s.upper_scale, s.rho0, s.rho_inf, s.l)
    }
}

impl<T: Real, const N: usize> From<FunnelMap<T, N>> for FunnelSpec<T, N> {
    fn from(f: FunnelMap<T, N>) -> Self {
        Self {
            lower_scale: f.c_lo,
            upper_scale: f.c_up,
            rho0: f.rho0,
            rho_inf: f.rho_inf,
            l: f.l,
        }
    }
}

/// The performance function `rho(t) = (rho(0) - rho_inf) e^{-l t} + rho_inf` of a funnel, as
/// plain parameters: the shape a design's funnel shrinks with, checked when a [`FunnelMap`] is
/// built from it ([`FunnelMap::over_box`]).
///
/// The funnel belongs to the map, not to the law: the laws of \[1\] and \[31\]
/// (`asmc_core::ppc_law`, `asmc_core::adaptive_pi_law`) take the map and never read its shape,
/// so the shape is checked once, here.
///
/// ```
/// use asmc_constraints::{FunnelMap, PerformanceFunction};
/// use nalgebra::Vector2;
/// let rho = PerformanceFunction::<f64>::ppc_paper();
/// let f = FunnelMap::over_box(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11), &rho).unwrap();
/// assert_eq!((f.rho0(), f.rho_inf(), f.l()), (1.0, 0.1, 0.2));
/// let bad = PerformanceFunction { rho_inf: 0.0, ..rho };
/// let err = FunnelMap::over_box(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11), &bad);
/// assert_eq!(err.unwrap_err().name, "rho_inf");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct PerformanceFunction<T> {
    /// `rho(0) >= rho_inf`.
    pub rho0: T,
    /// `rho_inf > 0`.
    pub rho_inf: T,
    /// Decay rate `l >= 0` (`0`: a constant funnel).
    pub l: T,
}

impl<T: Real> PerformanceFunction<T> {
    /// The funnel of the PPC \[1\] in Table 1 (Sec. V.C prints `rho_inf = 0.1`, `l = 0.2`;
    /// `rho(0) = 1`, not printed, is the reconstruction's choice: over a box, the funnel then
    /// starts as the box).
    pub fn ppc_paper() -> Self {
        Self {
            rho0: T::one(),
            rho_inf: c(0.1),
            l: c(0.2),
        }
    }

    /// The funnel of the adaptive PI \[31\] in Table 1 (Sec. V.C prints `eta_0 = 0.5`,
    /// `eta_inf = 0.25`, `a_0 = 0.5`, here `rho(0)`, `rho_inf`, `l`).
    pub fn adaptive_pi_paper() -> Self {
        Self {
            rho0: c(0.5),
            rho_inf: c(0.25),
            l: c(0.5),
        }
    }
}

impl<T: Real, const N: usize> FunnelMap<T, N> {
    /// The funnel `-c_lo rho(t) < x < c_up rho(t)`, `rho(t) = (rho0 - rho_inf) e^{-l t} +
    /// rho_inf`. Requires `c_lo, c_up > 0` componentwise (the funnel must contain the origin,
    /// the control objective), `rho_inf > 0`, `l >= 0` (`l = 0`: a constant funnel) and
    /// `rho0 >= rho_inf`, all finite, and walls whose `2 a b (a + b)` at `t = 0` is finite
    /// and whose squares at `rho_inf` are normal numbers (refused as `c_lo + c_up[k]`).
    ///
    /// ```
    /// use asmc_constraints::FunnelMap;
    /// use nalgebra::Vector2;
    /// let s = Vector2::new(1.0, 1.0);
    /// assert!(FunnelMap::new(s, s, 1.0, 0.1, 0.2).is_ok());
    /// assert_eq!(FunnelMap::new(s, s, 1.0, 0.0, 0.2).unwrap_err().name, "rho_inf");
    /// assert_eq!(FunnelMap::new(s, s, 1.0, 0.1, -0.2).unwrap_err().name, "l");
    /// assert_eq!(FunnelMap::new(s, s, 0.05, 0.1, 0.2).unwrap_err().name, "rho(0)");
    /// assert_eq!(FunnelMap::new(s, -s, 1.0, 0.1, 0.2).unwrap_err().name, "c_up[0]");
    /// let huge = Vector2::repeat(1e200);
    /// assert_eq!(FunnelMap::new(huge, huge, 1.0, 0.1, 0.2).unwrap_err().name, "c_lo + c_up[0]");
    /// ```
    pub fn new(
        lower_scale: SVector<T, N>,
        upper_scale: SVector<T, N>,
        rho0: T,
        rho_inf: T,
        l: T,
    ) -> Result<Self, ParamError> {
        for k in 0..N {
            validate::positive_as(
                &validate::component_name("c_lo", k),
                lower_scale[k],
                "> 0 (the funnel must contain the origin)",
            )?;
            validate::positive_as(
                &validate::component_name("c_up", k),
                upper_scale[k],
                "> 0 (the funnel must contain the origin)",
            )?;
        }
        validate::positive_as("rho_inf", rho_inf, "> 0")?;
        validate::non_negative_as("l", l, ">= 0")?;
        if !(is_finite(rho0) && rho0 >= rho_inf) {
            return Err(ParamError::new(
                "rho(0)",
                to_f64(rho0),
                format_args!(">= rho_inf = {}", to_f64(rho_inf)),
            ));
        }
        for k in 0..N {
            // The map forms 2 a b (a + b) and (a + b E)^2: the walls must keep them finite where
            // they are widest (t = 0) and normal where they are narrowest (rho_inf).
            let (a0, b0) = (lower_scale[k] * rho0, upper_scale[k] * rho0);
            let (a1, b1) = (lower_scale[k] * rho_inf, upper_scale[k] * rho_inf);
            let widest = (a0 + a0) * b0 * (a0 + b0);
            // 8 / MAX is just above the smallest normal number, in f32 and f64.
            let tiny = c::<T>(8.0) / T::max_value().unwrap_or_else(T::one);
            let representable = is_finite(widest)
                && is_finite((a0 + b0) * (a0 + b0))
                && a1 * a1 >= tiny
                && b1 * b1 >= tiny;
            if !representable {
                return Err(ParamError::new(
                    &*validate::component_name("c_lo + c_up", k),
                    to_f64(lower_scale[k] + upper_scale[k]),
                    format_args!(
                        "such that the walls a = c_lo rho, b = c_up rho give a finite 2 a b (a + b) at rho(0) = {} and a^2, b^2 not below the smallest normal number at rho_inf = {}",
                        to_f64(rho0),
                        to_f64(rho_inf)
                    ),
                ));
            }
        }
        Ok(Self {
            c_lo: lower_scale,
            c_up: upper_scale,
            rho0,
            rho_inf,
            l,
        })
    }

    /// The funnel that equals the box `delta1 < x < delta2` at `t = 0` and shrinks with the
    /// shape `rho(t)/rho(0)`: walls `delta1 rho(t)/rho(0)` and `delta2 rho(t)/rho(0)`.
    /// Requires `delta1 < 0 < delta2` (reported as `delta1[k]`, `delta2[k]`) and the rules of
    /// [`FunnelMap::new`].
    ///
    /// ```
    /// use asmc_constraints::FunnelMap;
    /// use nalgebra::Vector2;
    /// let f = FunnelMap::from_box(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11), 0.5, 0.25, 0.5)
    ///     .unwrap();
    /// assert!((f.upper(0.0) - Vector2::new(0.40, 0.11)).amax() < 1e-15);
    /// assert!((f.upper(1e3) - Vector2::new(0.20, 0.055)).amax() < 1e-15);
    /// assert_eq!(
    ///     FunnelMap::from_box(Vector2::new(0.1, -0.47), Vector2::new(0.4, 0.11), 1.0, 0.1, 0.2)
    ///         .unwrap_err().name,
    ///     "delta1[0]"
    /// );
    /// ```
    pub fn from_box(
        delta1: SVector<T, N>,
        delta2: SVector<T, N>,
        rho0: T,
        rho_inf: T,
        l: T,
    ) -> Result<Self, ParamError> {
        for k in 0..N {
            validate::negative_as(
                &validate::component_name("delta1", k),
                delta1[k],
                "< 0 (the funnel must contain the origin)",
            )?;
            validate::positive_as(
                &validate::component_name("delta2", k),
                delta2[k],
                "> 0 (the funnel must contain the origin)",
            )?;
        }
        let rho0 = validate::positive_as("rho(0)", rho0, "> 0")?;
        Self::new(-delta1 / rho0, delta2 / rho0, rho0, rho_inf, l)
    }

    /// [`FunnelMap::from_box`] with the shape given as a [`PerformanceFunction`].
    pub fn over_box(
        delta1: SVector<T, N>,
        delta2: SVector<T, N>,
        rho: &PerformanceFunction<T>,
    ) -> Result<Self, ParamError> {
        Self::from_box(delta1, delta2, rho.rho0, rho.rho_inf, rho.l)
    }

    /// The symmetric funnel `|x_k| < rho(t)` of \[1\]'s template.
    ///
    /// ```
    /// use asmc_constraints::FunnelMap;
    /// let f = FunnelMap::<f64, 2>::symmetric(1.0, 0.1, 0.2).unwrap();
    /// assert_eq!(f.rho(0.0), 1.0);
    /// ```
    pub fn symmetric(rho0: T, rho_inf: T, l: T) -> Result<Self, ParamError> {
        let one = SVector::repeat(T::one());
        Self::new(one, one, rho0, rho_inf, l)
    }

    /// `rho(t) = (rho(0) - rho_inf) e^{-l t} + rho_inf`.
    #[inline]
    pub fn rho(&self, t: T) -> T {
        (self.rho0 - self.rho_inf) * (-self.l * t).exp() + self.rho_inf
    }

    /// `rho_dot(t) = -l (rho(t) - rho_inf)`.
    #[inline]
    pub fn rho_dot(&self, t: T) -> T {
        -self.l * (self.rho0 - self.rho_inf) * (-self.l * t).exp()
    }

    /// The lower walls `-a(t) = -c_lo rho(t)` (negative).
    pub fn lower(&self, t: T) -> SVector<T, N> {
        -self.c_lo * self.rho(t)
    }

    /// The upper walls `b(t) = c_up rho(t)` (positive).
    pub fn upper(&self, t: T) -> SVector<T, N> {
        self.c_up * self.rho(t)
    }

    /// Lower-wall scales `c_lo`.
    pub fn lower_scale(&self) -> SVector<T, N> {
        self.c_lo
    }

    /// Upper-wall scales `c_up`.
    pub fn upper_scale(&self) -> SVector<T, N> {
        self.c_up
    }

    /// `rho(0)`.
    pub fn rho0(&self) -> T {
        self.rho0
    }

    /// `rho_inf`.
    pub fn rho_inf(&self) -> T {
        self.rho_inf
    }

    /// The decay rate `l`.
    pub fn l(&self) -> T {
        self.l
    }

    /// Checks that an initial state lies strictly inside the funnel at `t0`; PPC designs are
    /// only defined for such states. Reports the component as `x0[k]`.
    ///
    /// ```
    /// use asmc_constraints::FunnelMap;
    /// use nalgebra::Vector2;
    /// let f = FunnelMap::<f64, 2>::symmetric(1.0, 0.1, 0.2).unwrap();
    /// assert!(f.check_initial_state(&Vector2::new(0.5, -0.9), 0.0).is_ok());
    /// assert_eq!(f.check_initial_state(&Vector2::new(0.5, 1.0), 0.0).unwrap_err().name, "x0[1]");
    /// ```
    pub fn check_initial_state(&self, x0: &SVector<T, N>, t0: T) -> Result<(), ParamError> {
        match self.to_unconstrained(x0, t0) {
            Ok(_) => Ok(()),
            Err(ControlError::OutsideConstraint {
                component,
                value,
                lower,
                upper,
                ..
            }) => Err(ParamError::new(
                format_args!("x0[{component}]"),
                value,
                format_args!("in ({lower}, {upper}) (inside the funnel at t0)"),
            )),
            Err(_) => Err(ParamError::new(
                "t0",
                to_f64(t0),
                "finite, with a finite funnel rho(t0)",
            )),
        }
    }

    /// The gradient `Q = d eps/dx = 0.5 (a + b) / ((a + x)(b - x))` at `(x, t)` (the `Q` of
    /// \[1\]'s `u = -Phi^{-1} K1 Q eps`), computed from `x` directly.
    pub fn gradient(&self, x: &SVector<T, N>, t: T) -> Result<SVector<T, N>, ControlError> {
        let (rho, half) = self.rho_checked(t)?;
        let mut q = SVector::zeros();
        for k in 0..N {
            let (a, b) = (self.c_lo[k] * rho, self.c_up[k] * rho);
            let (lo, hi) = self.gaps(k, x[k], a, b, t)?;
            // One of lo, hi is at least (a + b)/2, so the product cannot underflow first.
            q[k] = half * (a + b) / lo / hi;
        }
        Ok(q)
    }

    #[inline]
    fn rho_checked(&self, t: T) -> Result<(T, T), ControlError> {
        let rho = self.rho(t);
        if is_finite(rho) && rho > T::zero() {
            Ok((rho, c(0.5)))
        } else {
            Err(ControlError::NonFinite {
                t: to_f64(t),
                what: "funnel rho(t)",
            })
        }
    }

    /// `(x + a, b - x)`, both `> 0`, or the typed error.
    #[inline]
    fn gaps(&self, k: usize, x: T, a: T, b: T, t: T) -> Result<(T, T), ControlError> {
        let lo = x + a;
        let hi = b - x;
        // `!(> 0)` also catches NaN.
        if lo > T::zero() && hi > T::zero() {
            Ok((lo, hi))
        } else {
            Err(ControlError::OutsideConstraint {
                t: to_f64(t),
                component: k,
                value: to_f64(x),
                lower: to_f64(-a),
                upper: to_f64(b),
            })
        }
    }
}

impl<T: Real, const N: usize> ConstraintMap<T, N> for FunnelMap<T, N> {
    fn to_unconstrained(&self, x: &SVector<T, N>, t: T) -> Result<SVector<T, N>, ControlError> {
        let (rho, half) = self.rho_checked(t)?;
        let mut eps = SVector::zeros();
        for k in 0..N {
            let (a, b) = (self.c_lo[k] * rho, self.c_up[k] * rho);
            let (lo, hi) = self.gaps(k, x[k], a, b, t)?;
            let xk = x[k];
            // ln(1 + x/a): ln_1p where 1 + x/a >= 1/2, else from the exact gap x + a.
            let l1 = if xk >= -half * a {
                (xk / a).ln_1p()
            } else {
                lo.ln() - a.ln()
            };
            // ln(1 - x/b), likewise.
            let l2 = if xk <= half * b {
                (-xk / b).ln_1p()
            } else {
                hi.ln() - b.ln()
            };
            eps[k] = half * (l1 - l2);
        }
        Ok(eps)
    }

    fn to_constrained(&self, eps: &SVector<T, N>, t: T) -> SVector<T, N> {
        let rho = self.rho(t);
        SVector::from_fn(|k, _| {
            let (a, b) = (self.c_lo[k] * rho, self.c_up[k] * rho);
            let w = a + b;
            let s = eps[k] + eps[k]; // s = 2 eps
            if s > T::one() {
                // x = b - b E (a + b)/(a + b E), E = e^{-s}: from the upper wall.
                let e = (-s).exp();
                b - b * e * w / (a + b * e)
            } else if s < -T::one() {
                // x = -a + a E (a + b)/(b + a E), E = e^{s}: from the lower wall.
                let e = s.exp();
                a * e * w / (b + a * e) - a
            } else {
                // x = a b (e^s - 1)/(a + b + a (e^s - 1)): accurate around the origin.
                let m = s.exp_m1();
                a * b * m / (w + a * m)
            }
        })
    }

    fn jacobian(&self, eps: &SVector<T, N>, t: T) -> SVector<T, N> {
        let rho = self.rho(t);
        SVector::from_fn(|k, _| {
            let (a, b) = (self.c_lo[k] * rho, self.c_up[k] * rho);
            let s = eps[k] + eps[k];
            // dx/deps = 2ab(a+b) E/(a + b E)^2 (E = e^{-s}, s >= 0), mirrored for s < 0.
            let two_ab_w = (a + a) * b * (a + b);
            if s >= T::zero() {
                let e = (-s).exp();
                let d = a + b * e;
                two_ab_w * e / (d * d)
            } else {
                let e = s.exp();
                let d = b + a * e;
                two_ab_w * e / (d * d)
            }
        })
    }

    fn uncertainty_gain(&self, eps: &SVector<T, N>, t: T) -> SVector<T, N> {
        let rho = self.rho(t);
        SVector::from_fn(|k, _| {
            let (a, b) = (self.c_lo[k] * rho, self.c_up[k] * rho);
            let s = eps[k] + eps[k];
            // g = (a + b)/J = (a + b E)^2 e^{|s|}/(2ab), with the same branches as J.
            let d = if s >= T::zero() {
                a + b * (-s).exp()
            } else {
                b + a * s.exp()
            };
            d * d * s.abs().exp() / ((a + a) * b)
        })
    }

    fn time_derivative(&self, eps: &SVector<T, N>, t: T) -> SVector<T, N> {
        // x is homogeneous of degree one in rho: dx/dt = (rho_dot/rho) x.
        let rate = -self.l * (T::one() - self.rho_inf / self.rho(t));
        self.to_constrained(eps, t) * rate
    }

    fn origin(&self, _t: T) -> SVector<T, N> {
        SVector::zeros()
    }

    fn bounds(&self, t: T) -> Option<(SVector<T, N>, SVector<T, N>)> {
        Some((self.lower(t), self.upper(t)))
    }
}
