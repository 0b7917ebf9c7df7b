//! Constraint maps: the invertible transformation between the constrained state `x` and the
//! unconstrained `zeta` (Sec. III.A). Implementations live in `asmc-constraints`.

use crate::error::ControlError;
use crate::real::Real;
use nalgebra::SVector;

/// A componentwise, possibly time-varying, diffeomorphism from an open box-like set of `x` onto
/// `R^N`: `x = Xi(zeta, t)`, eq. (4), and its inverse `zeta = Psi^{-1}(x, t)`, eq. (5).
///
/// Componentwise means `x_k` depends on `zeta_k` only, so the Jacobian is diagonal and returned
/// as a vector. Every map of the paper and its comparison designs has this form (the logistic
/// box, the identity, prescribed-performance funnels); it keeps the control step free of matrix
/// inversions beyond `Phi`.
///
/// # The contract
///
/// The controller and the verification library (`asmc-verify`) rely on the following; a map
/// that breaks a rule is not refused by the controller, it makes its certificates' claims
/// false. `asmc_verify::conformance::check_map` checks every rule on a grid of points and times
/// (a grid without points is refused), including points on and beyond the walls for rule 1,
/// and `check_point` at one point, for a proptest of one's own; run it on a new map.
///
/// 1. **Inverse pair.** For every `zeta` and `t`, `x = to_constrained(zeta, t)` is finite,
///    strictly inside the set ([`contains`](Self::contains), and strictly inside
///    [`bounds`](Self::bounds) when the map has them), and `to_unconstrained(x, t) = zeta`
///    (up to rounding). A state on or outside the set is refused by `to_unconstrained` with
///    [`ControlError::OutsideConstraint`], never clamped.
/// 2. **Jacobian = derivative.** `jacobian(zeta, t)_k = d x_k / d zeta_k` at fixed `t`, and
///    `d x_j / d zeta_k = 0` for `j != k` (componentwise).
/// 3. **Monotone.** `jacobian_k > 0` and finite everywhere: each `x_k` increases with `zeta_k`
///    (so the controller's `Phi^{-1} J` has the sign the laws assume).
/// 4. **Time derivative.** `time_derivative(zeta, t) = d x / d t` at fixed `zeta` (zero for a
///    static map).
/// 5. **Origin.** `to_constrained(origin(t), t) = 0`: `zeta0(t)` is the image of `x = 0` and
///    `chi = zeta - zeta0`. The certificates of `asmc-verify` (their `sigma_rate`) assume a
///    constant `zeta0`; the conformance report says whether it is.
/// 6. **Uncertainty gain and the perturbation scale.** `uncertainty_gain_k > 0` and finite,
///    and it splits the perturbation's passage into the `zeta` dynamics
///    `zeta_dot = J^{-1}(xdot - partial_t x)` as `J^{-1} alpha = g (D alpha)` with `D`
///    diagonal, `|D_k| <= s`: that is, `1/(J_k g_k) <= s` for every channel, `zeta` and `t`.
///    `g` enters the control through `||f||` (the gain's `h ||f||`); `s` is what
///    `asmc-verify` calls the map's `PerturbationScale` (`perturbation_scale()`), and enters
///    the certificates' `q* = s alpha_bar + beta_hi/beta_lo - 1` (reading 3 of
///    `docs/readings.md`). For the logistic box `g = Psi_zeta^{-1}`, `J g = Lambda`, so
///    `s = 1/min lambda`; for the identity `g = 1`, `s = 1`; for a funnel `J g = a(t) + b(t)`,
///    `s = 1/min_k ((c_lo_k + c_up_k) rho_inf)`. The split is the map's choice (a larger `g`
///    with a smaller `s` makes the gain larger and `q*` smaller); a wrong split (an `s` below
///    `max 1/(J g)`) is what the conformance test refuses.
///
/// # Maps that are not componentwise
///
/// A set such as the norm ball `||w|| < r` has no componentwise diffeomorphism onto `R^N`
/// (its natural maps, e.g. the radial `x = r tanh(||zeta||) zeta/||zeta||`, have full
/// Jacobians), and this trait cannot express one: the control step forms `J v` and the
/// certificates divide by `J` channel by channel, so a full Jacobian would need a matrix
/// product and a solve in every step and a different uncertainty-gain contract (`||J^{-1} G||`
/// instead of `max 1/(J_k g_k)`). It is not supported; the conformance test refuses such a map
/// with its `Componentwise` rule. What to use instead:
///
/// - the largest box inside the set (for the ball, half-width `r/sqrt(N)` per channel, with the
///   logistic box or a user map over it): conservative, and the theorems apply as they are;
/// - or coordinates in which the set is a box, moved into the model: for the ball, polar
///   coordinates `(rho, phi)` with `0 < rho < r` a box channel, the plant written in them
///   (`Phi` and `alpha` transformed) and the controller composed over those coordinates.
pub trait ConstraintMap<T: Real, const N: usize> {
    /// `zeta = Psi^{-1}(x, t)`, eq. (5). A state on or outside the set is an error
    /// ([`ControlError::OutsideConstraint`]), never a clamp.
    fn to_unconstrained(&self, x: &SVector<T, N>, t: T) -> Result<SVector<T, N>, ControlError>;

    /// `x = Xi(zeta, t)`, eq. (4).
    fn to_constrained(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N>;

    /// Diagonal of `dx/dzeta` at fixed `t`; for the logistic box, `Lambda Psi_zeta` of (6).
    fn jacobian(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N>;

    /// Diagonal of the coefficient `g(zeta)` that multiplies the normalised perturbation in
    /// the `zeta` dynamics (6): for the logistic box `g = Psi_zeta^{-1}` (the `Lambda^{-1}` goes
    /// into `alpha~`), for the identity `g = I`. It enters the gain through `||f||`.
    fn uncertainty_gain(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N>;

    /// Both diagonals at once, `(jacobian, uncertainty_gain)`, for a map where they share work
    /// (the logistic box: one `exp` per component for both). The default calls
    /// [`ConstraintMap::jacobian`] and [`ConstraintMap::uncertainty_gain`].
    #[inline]
    fn jacobian_and_gain(&self, zeta: &SVector<T, N>, t: T) -> (SVector<T, N>, SVector<T, N>) {
        (self.jacobian(zeta, t), self.uncertainty_gain(zeta, t))
    }

    /// `zeta = Psi^{-1}(x, t)`, eq. (5), with the two diagonals at that `zeta`:
    /// `(zeta, jacobian, uncertainty_gain)`, what one evaluation of the controller needs from
    /// the map, in one call. The default is the composition
    /// [`to_unconstrained`](ConstraintMap::to_unconstrained) then
    /// [`jacobian_and_gain`](ConstraintMap::jacobian_and_gain); a map that can form the
    /// diagonals from `x` more cheaply overrides it (the logistic box: from the distances to its
    /// walls, without an `exp`), agreeing with the default up to rounding. Refuses what
    /// `to_unconstrained` refuses.
    #[inline]
    #[allow(clippy::type_complexity)] // three diagonals, named in the doc
    fn to_unconstrained_with_jacobian_and_gain(
        &self,
        x: &SVector<T, N>,
        t: T,
    ) -> Result<(SVector<T, N>, SVector<T, N>, SVector<T, N>), ControlError> {
        let zeta = self.to_unconstrained(x, t)?;
        let (jac, g) = self.jacobian_and_gain(&zeta, t);
        Ok((zeta, jac, g))
    }

    /// `partial x / partial t` at fixed `zeta`: zero for a static map.
    fn time_derivative(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N> {
        let _ = (zeta, t);
        SVector::zeros()
    }

    /// Whether the map does not move: [`time_derivative`](Self::time_derivative) is zero for
    /// every `zeta` and `t` (rule 4), so the controller skips it rather than add a zero on the
    /// control step's chain (`j v + 0` is an addition like any other in floating point). The
    /// default `false` is always safe; a map that keeps the default `time_derivative` may return
    /// `true` (the logistic box, the identity). A map that moves must return `false`.
    #[inline]
    fn is_static(&self) -> bool {
        false
    }

    /// `zeta0(t)`, the image of `x = 0` (after (5)); `chi = zeta - zeta0`.
    fn origin(&self, t: T) -> SVector<T, N>;

    /// Whether `x` lies strictly inside the set at time `t`.
    fn contains(&self, x: &SVector<T, N>, t: T) -> bool {
        self.to_unconstrained(x, t).is_ok()
    }

    /// The open box `(lower, upper)` the map keeps `x` in at time `t`, if it is a box (the
    /// identity keeps nothing: `None`, the default). For reports and figures.
    fn bounds(&self, t: T) -> Option<(SVector<T, N>, SVector<T, N>)> {
        let _ = t;
        None
    }
}

impl<T: Real, const N: usize, M: ConstraintMap<T, N> + ?Sized> ConstraintMap<T, N> for &M {
    fn to_unconstrained(&self, x: &SVector<T, N>, t: T) -> Result<SVector<T, N>, ControlError> {
        (**self).to_unconstrained(x, t)
    }
    fn to_constrained(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N> {
        (**self).to_constrained(zeta, t)
    }
    fn jacobian(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N> {
        (**self).jacobian(zeta, t)
    }
    fn uncertainty_gain(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N> {
        (**self).uncertainty_gain(zeta, t)
    }
    fn jacobian_and_gain(&self, zeta: &SVector<T, N>, t: T) -> (SVector<T, N>, SVector<T, N>) {
        (**self).jacobian_and_gain(zeta, t)
    }
    #[inline]
    #[allow(clippy::type_complexity)] // as in the trait
    fn to_unconstrained_with_jacobian_and_gain(
        &self,
        x: &SVector<T, N>,
        t: T,
    ) -> Result<(SVector<T, N>, SVector<T, N>, SVector<T, N>), ControlError> {
        (**self).to_unconstrained_with_jacobian_and_gain(x, t)
    }
    fn time_derivative(&self, zeta: &SVector<T, N>, t: T) -> SVector<T, N> {
        (**self).time_derivative(zeta, t)
    }
    #[inline]
    fn is_static(&self) -> bool {
        (**self).is_static()
    }
    fn origin(&self, t: T) -> SVector<T, N> {
        (**self).origin(t)
    }
    fn contains(&self, x: &SVector<T, N>, t: T) -> bool {
        (**self).contains(x, t)
    }
    fn bounds(&self, t: T) -> Option<(SVector<T, N>, SVector<T, N>)> {
        (**self).bounds(t)
    }
}
