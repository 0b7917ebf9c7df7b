//! Sliding surfaces: the variable `sigma` a law drives to a bound.

use crate::error::ParamError;
use crate::real::{c, Real};
use crate::signals::{norm, sig_pow};
use crate::state::StateSpace;
use crate::validate;
use nalgebra::SVector;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// A sliding variable `sigma(chi, state)` with its own state and the drift it adds to
/// `sigma_dot` beyond `chi_dot`.
pub trait SlidingSurface<T: Real, const N: usize> {
    /// The surface's state (an integral, or nothing).
    type State: StateSpace<T> + Copy + PartialEq;
    /// The state at the start of a run.
    fn initial_state(&self) -> Self::State;
    /// `sigma` from the error `chi` and the state.
    fn sigma(&self, chi: &SVector<T, N>, state: &Self::State) -> SVector<T, N>;
    /// `sigma_dot - chi_dot`: the term a law cancels (`Omega [chi]^mu` for (7)).
    fn drift(&self, chi: &SVector<T, N>) -> SVector<T, N>;
    /// The state's time derivative.
    fn state_derivative(&self, chi: &SVector<T, N>, state: &Self::State) -> Self::State;
    /// Both at once, for a surface whose drift and rate share work (the PI surface's
    /// `[chi]^mu`). The default calls [`SlidingSurface::drift`] and
    /// [`SlidingSurface::state_derivative`].
    #[inline]
    fn drift_and_rate(
        &self,
        chi: &SVector<T, N>,
        state: &Self::State,
    ) -> (SVector<T, N>, Self::State) {
        (self.drift(chi), self.state_derivative(chi, state))
    }
    /// [`SlidingSurface::drift_and_rate`] and the drift's squared norm `||drift||^2` (the
    /// controller's `||f||` reads it), for a surface that has the norm by a shorter path than
    /// the drift itself. The default squares the drift.
    #[inline]
    fn drift_rate_and_norm_squared(
        &self,
        chi: &SVector<T, N>,
        state: &Self::State,
    ) -> (SVector<T, N>, Self::State, T) {
        let (drift, rate) = self.drift_and_rate(chi, state);
        let sq = drift.norm_squared();
        (drift, rate, sq)
    }
}

/// The PI sliding variable (7): `sigma = chi + Omega int_0^t [chi]^mu dt`, `Omega` diagonal
/// positive definite, `0 < mu <= 1` (`mu = 1`: conventional PI; `mu < 1`: non-singular terminal).
///
/// Serialised as its [`PiSurfaceSpec`]: deserialising goes through the constructor's checks.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "PiSurfaceSpec<T, N>", into = "PiSurfaceSpec<T, N>")
)]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct PiSurface<T: Real, const N: usize> {
    omega: SVector<T, N>,
    mu: T,
}

impl<T: Real, const N: usize> PiSurface<T, N> {
    /// Validates `Omega = diag(omega) > 0` and `mu in (0, 1]`.
    ///
    /// ```
    /// use asmc_core::PiSurface;
    /// use nalgebra::Vector2;
    /// let s = PiSurface::new(Vector2::new(0.2, 0.2), 0.75).unwrap();
    /// assert_eq!(s.mu(), 0.75);
    /// assert!(PiSurface::new(Vector2::new(0.2, 0.2), 1.5).is_err());
    /// ```
    pub fn new(omega: SVector<T, N>, mu: T) -> Result<Self, ParamError> {
        Ok(Self {
            omega: validate::positive_diag("Omega", &omega)?,
            mu: validate::in_half_open("mu", mu, 0.0, 1.0)?,
        })
    }
    /// The diagonal of `Omega`.
    pub fn omega(&self) -> SVector<T, N> {
        self.omega
    }
    /// The exponent `mu`.
    pub fn mu(&self) -> T {
        self.mu
    }

    /// `[chi]^mu` of (7), `sig_pow(chi, mu)` with its `powf` replaced by square roots where
    /// `mu` allows: `[y]^mu = y ||y||^(mu - 1)`, so `mu = 1`: `chi`; `mu = 3/4`:
    /// `chi / sqrt(sqrt(||chi||))`; `mu = 1/2`: `chi / sqrt(||chi||)` (`0` at `chi = 0`).
    /// Other exponents: [`sig_pow`].
    #[inline(always)]
    fn chi_pow(&self, chi: &SVector<T, N>) -> SVector<T, N> {
        let mu = self.mu;
        if mu == T::one() {
            return *chi;
        }
        if let Some((p, _)) = self.chi_pow_by_roots(chi) {
            return p;
        }
        sig_pow(chi, mu)
    }

    /// At `mu = 1/2` and `3/4`: `[chi]^mu = chi / d` with `d = ||chi||^(1 - mu)` by square
    /// roots, and `d^2` as the roots give it (`||chi||`, or `sqrt(||chi||)`; `0` at `chi = 0`,
    /// where `[chi]^mu = 0`). `None` at other exponents.
    #[inline(always)]
    fn chi_pow_by_roots(&self, chi: &SVector<T, N>) -> Option<(SVector<T, N>, T)> {
        let mu = self.mu;
        let half = c::<T>(0.5);
        if mu != half && mu != c::<T>(0.75) {
            return None;
        }
        let n = norm(chi);
        if n == T::zero() {
            return Some((SVector::zeros(), T::zero()));
        }
        let root = n.sqrt();
        let (d, d_sq) = if mu == half {
            (root, n)
        } else {
            (root.sqrt(), root)
        };
        Some((chi.map(|v| v / d), d_sq))
    }
}

/// The serialised form of a [`PiSurface`], its constructor's arguments: deserialising goes
/// through the same checks, so a stored value is validated like a constructed one.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: Real + Serialize",
        deserialize = "T: Real + Deserialize<'de>"
    ))
)]
pub struct PiSurfaceSpec<T: Real, const N: usize> {
    /// Diagonal of `Omega > 0`.
    pub omega: SVector<T, N>,
    /// Exponent `mu` in `(0, 1]`.
    pub mu: T,
}

impl<T: Real, const N: usize> TryFrom<PiSurfaceSpec<T, N>> for PiSurface<T, N> {
    type Error = ParamError;
    fn try_from(s: PiSurfaceSpec<T, N>) -> Result<Self, ParamError> {
        PiSurface::new(s.omega, s.mu)
    }
}

impl<T: Real, const N: usize> From<PiSurface<T, N>> for PiSurfaceSpec<T, N> {
    fn from(v: PiSurface<T, N>) -> Self {
        Self {
            omega: v.omega,
            mu: v.mu,
        }
    }
}

impl<T: Real, const N: usize> SlidingSurface<T, N> for PiSurface<T, N> {
    type State = SVector<T, N>;
    fn initial_state(&self) -> Self::State {
        SVector::zeros()
    }
    #[inline]
    fn sigma(&self, chi: &SVector<T, N>, integral: &Self::State) -> SVector<T, N> {
        chi + self.omega.component_mul(integral)
    }
    #[inline]
    fn drift(&self, chi: &SVector<T, N>) -> SVector<T, N> {
        self.omega.component_mul(&self.chi_pow(chi))
    }
    #[inline]
    fn state_derivative(&self, chi: &SVector<T, N>, _integral: &Self::State) -> Self::State {
        self.chi_pow(chi)
    }
    // Always inlined, as are the other parts the control step calls: out of line (LLVM's choice
    // with `#[inline]`), `chi` and the results went through memory on the step's longest chain.
    #[inline(always)]
    fn drift_and_rate(
        &self,
        chi: &SVector<T, N>,
        _integral: &Self::State,
    ) -> (SVector<T, N>, Self::State) {
        let p = self.chi_pow(chi);
        (self.omega.component_mul(&p), p)
    }
    /// At `mu = 1/2` and `3/4`, `||Omega [chi]^mu||^2 = ||Omega chi||^2 ||chi||^(2 mu - 2)`:
    /// `||Omega chi||^2 / ||chi||` and `||Omega chi||^2 / sqrt(||chi||)`, from the first
    /// square roots of `[chi]^mu` rather than from the drift, so that `||f||` does not wait for
    /// the last square root and the division (the longest chain of the control step at
    /// `mu = 3/4`). Where `||Omega chi||^2` over- or underflows, and at other exponents, the
    /// drift is squared. Agrees with squaring the drift to a few ulps
    /// (`asmc-core/tests/fast_paths.rs`).
    #[inline(always)]
    fn drift_rate_and_norm_squared(
        &self,
        chi: &SVector<T, N>,
        _integral: &Self::State,
    ) -> (SVector<T, N>, Self::State, T) {
        if let Some((rate, d_sq)) = self.chi_pow_by_roots(chi) {
            let drift = self.omega.component_mul(&rate);
            let w = self.omega.component_mul(chi).norm_squared();
            let sq = if d_sq == T::zero() {
                T::zero()
            } else if crate::signals::plain_sum_of_squares(w) {
                w / d_sq
            } else {
                drift.norm_squared()
            };
            return (drift, rate, sq);
        }
        let rate = self.chi_pow(chi);
        let drift = self.omega.component_mul(&rate);
        let sq = drift.norm_squared();
        (drift, rate, sq)
    }
}

/// The plain surface `sigma = chi`, for designs without integral action (\[12\], \[13\]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct PlainSurface;

impl<T: Real, const N: usize> SlidingSurface<T, N> for PlainSurface {
    type State = ();
    fn initial_state(&self) {}
    #[inline]
    fn sigma(&self, chi: &SVector<T, N>, _s: &()) -> SVector<T, N> {
        *chi
    }
    #[inline]
    fn drift(&self, _chi: &SVector<T, N>) -> SVector<T, N> {
        SVector::zeros()
    }
    #[inline]
    fn state_derivative(&self, _chi: &SVector<T, N>, _s: &()) {}
}
