use asmc_core::real::to_f64;
use asmc_core::{validate, ConstraintMap, ControlError, ParamError, Real};
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// The logistic box map of the paper, (4)-(6), on the open box `delta1 < x < delta2` with
/// `delta1 < 0 < delta2`:
///
/// `x = delta1 + Lambda psi(zeta)`, `psi(z) = e^z/(1+e^z)`, `Lambda = diag(delta2 - delta1)` (4);
/// `zeta_k = ln((x_k - delta1_k)/(delta2_k - x_k))` (5); `zeta0 = ln(-delta1/delta2)`;
/// `dx/dzeta = Lambda Psi_zeta`, `Psi_zeta = diag(psi (1 - psi))`, `g = Psi_zeta^{-1}` (6).
///
/// Numerics: (5) is evaluated as `ln(x - delta1) - ln(delta2 - x)` (no ratio that can underflow),
/// and (4) from the nearer wall (`delta2 - Lambda psi(-zeta)` for `zeta > 0`), so a state a few
/// ulps from a wall round-trips instead of landing on it. A state on or outside the box is a
/// [`ControlError::OutsideConstraint`], never a clamp.
///
/// Serialised as its [`LogisticBoxSpec`] (the corners only): deserialising goes through
/// [`LogisticBox::new`], and `Lambda`, `zeta0` are recomputed, never read.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "LogisticBoxSpec<T, N>", into = "LogisticBoxSpec<T, N>")
)]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct LogisticBox<T: Real, const N: usize> {
    delta1: SVector<T, N>,
    delta2: SVector<T, N>,
    lambda: SVector<T, N>,
    zeta0: SVector<T, N>,
}

impl<T: Real, const N: usize> LogisticBox<T, N> {
    /// The box `delta1 < x < delta2`; requires `delta1 < 0 < delta2` in every component (the
    /// origin, the control objective, must be inside), all finite, and a finite width
    /// `delta2 - delta1` (refused as `delta2 - delta1[k]`).
    ///
    /// ```
    /// use asmc_constraints::LogisticBox;
    /// use nalgebra::Vector2;
    /// let b = LogisticBox::new(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11)).unwrap();
    /// assert!(LogisticBox::new(Vector2::new(0.1, -0.47), Vector2::new(0.40, 0.11)).is_err());
    /// let too_wide = LogisticBox::new(Vector2::repeat(-f64::MAX), Vector2::repeat(f64::MAX));
    /// assert_eq!(too_wide.unwrap_err().name, "delta2 - delta1[0]");
    /// # let _ = b;
    /// ```
    pub fn new(delta1: SVector<T, N>, delta2: SVector<T, N>) -> Result<Self, ParamError> {
        for k in 0..N {
            validate::negative_as(
                &validate::component_name("delta1", k),
                delta1[k],
                "< 0 (the box must contain the origin)",
            )?;
            validate::positive_as(
                &validate::component_name("delta2", k),
                delta2[k],
                "> 0 (the box must contain the origin)",
            )?;
        }
        let lambda = delta2 - delta1;
        for k in 0..N {
            // Finite corners can still be a box too wide to represent (`[-MAX, MAX]`).
            validate::positive_as(
                &validate::component_name("delta2 - delta1", k),
                lambda[k],
                "finite (the box's width must not overflow)",
            )?;
        }
        let zeta0 = delta1.zip_map(&delta2, |a, b| (-a).ln() - b.ln());
        Ok(Self {
            delta1,
            delta2,
            lambda,
            zeta0,
        })
    }
    /// Lower corner `delta1`.
    pub fn delta1(&self) -> SVector<T, N> {
        self.delta1
    }
    /// Upper corner `delta2`.
    pub fn delta2(&self) -> SVector<T, N> {
        self.delta2
    }
    /// `diag(Lambda) = delta2 - delta1`.
    pub fn lambda(&self) -> SVector<T, N> {
        self.lambda
    }
}

/// The serialised form of a [`LogisticBox`]: its corners. Deserialising goes through
/// [`LogisticBox::new`], so a stored box is validated like a constructed one.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct LogisticBoxSpec<T: Real, const N: usize> {
    /// Lower corner `delta1 < 0`.
    pub delta1: SVector<T, N>,
    /// Upper corner `delta2 > 0`.
    pub delta2: SVector<T, N>,
}

impl<T: Real, const N: usize> TryFrom<LogisticBoxSpec<T, N>> for LogisticBox<T, N> {
    type Error = ParamError;
    fn try_from(s: LogisticBoxSpec<T, N>) -> Result<Self, ParamError> {
        LogisticBox::new(s.delta1, s.delta2)
    }
}

impl<T: Real, const N: usize> From<LogisticBox<T, N>> for LogisticBoxSpec<T, N> {
    fn from(b: LogisticBox<T, N>) -> Self {
        Self {
            delta1: b.delta1,
            delta2: b.delta2,
        }
    }
}

/// `psi(z) (1 - psi(z)) = e^{-|z|} / (1 + e^{-|z|})^2`, even in `z`, never cancelling, and its
/// reciprocal `g = (1 + e^{-|z|})^2 / e^{-|z|}` of (6): one `exp` for both.
#[inline]
fn psi_dot_and_reciprocal<T: Real>(z: T) -> (T, T) {
    let e = (-z.abs()).exp();
    let d = T::one() + e;
    let d2 = d * d;
    (e / d2, d2 / e)
}

impl<T: Real, const N: usize> LogisticBox<T, N> {
    /// The distances to the walls, `lo = x_k - delta1_k` and `hi = delta2_k - x_k`, both `> 0`
    /// strictly inside; a state on or outside the box is refused.
    #[inline]
    fn gaps(&self, x: &SVector<T, N>, t: T, k: usize) -> Result<(T, T), ControlError> {
        let lo = x[k] - self.delta1[k];
        let hi = self.delta2[k] - x[k];
        // `!(> 0)` also catches NaN.
        if lo > T::zero() && hi > T::zero() {
            Ok((lo, hi))
        } else {
            Err(ControlError::OutsideConstraint {
                t: to_f64(t),
                component: k,
                value: to_f64(x[k]),
                lower: to_f64(self.delta1[k]),
                upper: to_f64(self.delta2[k]),
            })
        }
    }
}

/// (5) from the distances to the walls, `zeta = ln(lo / hi)`: with one logarithm while the
/// ratio is far from under- and overflow (`eps <= lo / hi <= 1 / eps`); within `eps` of a wall,
/// the difference of two logarithms, which cannot underflow.
#[inline]
fn zeta_from_gaps<T: Real>(lo: T, hi: T) -> T {
    zeta_from_gaps_and_ratio(lo, hi, lo / hi)
}

/// [`zeta_from_gaps`] with the ratio `lo / hi` formed by the caller (for all channels at once).
#[inline(always)]
fn zeta_from_gaps_and_ratio<T: Real>(lo: T, hi: T, ratio: T) -> T {
    let eps = T::default_epsilon();
    if lo >= hi * eps && hi >= lo * eps {
        ratio.ln()
    } else {
        lo.ln() - hi.ln()
    }
}

/// The Jacobian `J = Lambda psi (1 - psi)` of (6) and `g = 1/(psi (1 - psi))` from the distances
/// to the walls, without an `exp`: `psi = lo / Lambda` and `1 - psi = hi / Lambda`, so
/// `J = lo hi / Lambda` and `g = Lambda^2 / (lo hi) = Lambda / J`.
///
/// Numerics: formed as `min(lo, hi) * (max(lo, hi) / Lambda)`. Since `lo + hi = Lambda`, the
/// larger distance is at least `Lambda / 2`, so the quotient lies in `[1/2, 1]` (up to
/// rounding) and `J` is at least half the smaller distance, a positive float: the product
/// cannot underflow however close `x` is to a wall, and `J` is accurate to a few ulps (the exp
/// form's `e^{-|zeta|}` carries the rounding of `zeta` instead, a relative `|zeta| eps`). `g`
/// overflows only where the exp form's does (`J` below `Lambda / MAX`).
#[inline(always)]
fn jacobian_and_gain_from_gaps<T: Real, const N: usize>(
    lo: &SVector<T, N>,
    hi: &SVector<T, N>,
    lambda: &SVector<T, N>,
) -> (SVector<T, N>, SVector<T, N>) {
    let near = lo.zip_map(hi, |lo, hi| if lo <= hi { lo } else { hi });
    let far = lo.zip_map(hi, |lo, hi| if lo <= hi { hi } else { lo });
    let jac = near.component_mul(&far.component_div(lambda));
    let g = lambda.component_div(&jac);
    (jac, g)
}

impl<T: Real, const N: usize> ConstraintMap<T, N> for LogisticBox<T, N> {
    #[inline]
    fn to_unconstrained(&self, x: &SVector<T, N>, t: T) -> Result<SVector<T, N>, ControlError> {
        let mut zeta = SVector::zeros();
        for k in 0..N {
            let (lo, hi) = self.gaps(x, t, k)?;
            zeta[k] = zeta_from_gaps(lo, hi);
        }
        Ok(zeta)
    }

    /// (5) and (6) from the distances to the walls that (5) forms: no `exp`
    /// (see `jacobian_and_gain_from_gaps` in the source for the numerics near the walls).
    #[inline(always)]
    fn to_unconstrained_with_jacobian_and_gain(
        &self,
        x: &SVector<T, N>,
        t: T,
    ) -> Result<(SVector<T, N>, SVector<T, N>, SVector<T, N>), ControlError> {
        // Every channel's distances first, then each formula on all channels at once: the
        // divisions of the channels pair up (packed), instead of one division per channel
        // and formula. The same operations on each channel as one channel at a time.
        let mut lo = SVector::<T, N>::zeros();
        let mut hi = SVector::<T, N>::zeros();
        for k in 0..N {
            (lo[k], hi[k]) = self.gaps(x, t, k)?;
        }
        let ratio = lo.component_div(&hi);
        let zeta = SVector::from_fn(|k, _| zeta_from_gaps_and_ratio(lo[k], hi[k], ratio[k]));
        let (jac, g) = jacobian_and_gain_from_gaps(&lo, &hi, &self.lambda);
        Ok((zeta, jac, g))
    }

    #[inline]
    fn to_constrained(&self, zeta: &SVector<T, N>, _t: T) -> SVector<T, N> {
        SVector::from_fn(|k, _| {
            let z = zeta[k];
            if z <= T::zero() {
                let e = z.exp();
                self.delta1[k] + self.lambda[k] * (e / (T::one() + e))
            } else {
                let e = (-z).exp();
                self.delta2[k] - self.lambda[k] * (e / (T::one() + e))
            }
        })
    }

    #[inline]
    fn jacobian(&self, zeta: &SVector<T, N>, _t: T) -> SVector<T, N> {
        SVector::from_fn(|k, _| self.lambda[k] * psi_dot_and_reciprocal(zeta[k]).0)
    }

    #[inline]
    fn uncertainty_gain(&self, zeta: &SVector<T, N>, _t: T) -> SVector<T, N> {
        // g = 1/(psi (1 - psi)) = (1 + e^{-|z|})^2 / e^{-|z|}.
        zeta.map(|z| psi_dot_and_reciprocal(z).1)
    }

    #[inline]
    fn jacobian_and_gain(&self, zeta: &SVector<T, N>, _t: T) -> (SVector<T, N>, SVector<T, N>) {
        let mut jac = SVector::zeros();
        let mut g = SVector::zeros();
        for k in 0..N {
            let (p, r) = psi_dot_and_reciprocal(zeta[k]);
            jac[k] = self.lambda[k] * p;
            g[k] = r;
        }
        (jac, g)
    }

    #[inline]
    fn origin(&self, _t: T) -> SVector<T, N> {
        self.zeta0
    }
    /// The box does not move (`time_derivative` is the default zero).
    #[inline]
    fn is_static(&self) -> bool {
        true
    }

    fn bounds(&self, _t: T) -> Option<(SVector<T, N>, SVector<T, N>)> {
        Some((self.delta1, self.delta2))
    }
}
