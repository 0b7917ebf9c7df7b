//! Unicycle and image-plane kinematics of the leader-follower pair, eqs. (28)-(30).
//!
//! Pure functions, shared by the plant (which integrates the unicycles in configuration space)
//! and the model (which the controller uses). The printed (30) was checked against a direct
//! differentiation of `pi = [y_ij / x_ij, z_i / x_ij]` along (29): with `1/x_ij = v/z_i`,
//!
//! ```text
//! u' = (v/z_i) b_i (sin th_ij - u cos th_ij) + (u v / z_i) b_j - (1 + u^2) w_j
//! v' = -(v^2/z_i) b_i cos th_ij            + (v^2 / z_i) b_j - u v w_j
//! ```
//!
//! which is (30) as printed (tests compare it with finite differences of the geometry).

use asmc_core::real::{c, is_finite};
use asmc_core::Real;
use nalgebra::{Matrix2, Vector2};
use serde::{Deserialize, Serialize};

/// A planar pose in the fixed frame: position `(x, y)` and heading `theta`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose<T> {
    /// `x` (m).
    pub x: T,
    /// `y` (m).
    pub y: T,
    /// Heading `theta` (rad), not wrapped.
    pub theta: T,
}

impl<T: Real> Pose<T> {
    /// A pose from its components.
    pub fn new(x: T, y: T, theta: T) -> Self {
        Self { x, y, theta }
    }

    /// The unicycle rate `(b cos theta, b sin theta, w)` for body velocities `(b, w)`.
    pub fn rate(&self, b: T, w: T) -> Self {
        Self {
            x: b * self.theta.cos(),
            y: b * self.theta.sin(),
            theta: w,
        }
    }

    /// The unicycle's exact flow at constant body velocities `(b, w)` over a path parameter
    /// `ds` (the time integral of the speed scale over the segment: the span for the
    /// leader, `int beta(t) dt` for the follower in the `gain` mode): with
    /// `theta' = w s'`, `x' = b s' cos theta`, `y' = b s' sin theta`, the pose moves by
    /// `dtheta = w ds`, `dx = b ds cos(theta + dtheta/2) sinc(dtheta/2)`,
    /// `dy = b ds sin(theta + dtheta/2) sinc(dtheta/2)` (the chord of the arc; a straight
    /// line at `w = 0`, where [`sinc`] is 1).
    pub fn flowed(&self, b: T, w: T, ds: T) -> Self {
        let dtheta = w * ds;
        let half = dtheta * c::<T>(0.5);
        let chord = b * ds * sinc(half);
        let (s, c) = (self.theta + half).sin_cos();
        Self {
            x: self.x + chord * c,
            y: self.y + chord * s,
            theta: self.theta + dtheta,
        }
    }

    /// `self + h * d`, componentwise.
    pub fn axpy(&self, h: T, d: &Self) -> Self {
        Self {
            x: self.x + h * d.x,
            y: self.y + h * d.y,
            theta: self.theta + h * d.theta,
        }
    }
}

/// `sinc(x) = sin(x) / x`, 1 at 0: below `|x| = 0.1` its series
/// `1 - x^2/3! + x^4/5! - x^6/7! + x^8/9!` (truncation error below `x^10 / 11! < 3e-18`, under
/// half an ulp of 1), so that it is exact to round-off at and near `0` rather than `0/0`, and
/// costs no `sin` for the short arcs of a hold interval.
pub fn sinc<T: Real>(x: T) -> T {
    if x.abs() < c::<T>(0.1) {
        let x2 = x * x;
        // Horner form of the series, innermost term first.
        let r = T::one() - x2 / c::<T>(72.0);
        let r = T::one() - x2 / c::<T>(42.0) * r;
        let r = T::one() - x2 / c::<T>(20.0) * r;
        T::one() - x2 / c::<T>(6.0) * r
    } else {
        x.sin() / x
    }
}

/// The leader's pose relative to the follower, in the follower's body frame: `r_ij = (x, y)`
/// of (28) and `theta_ij = theta_i - theta_j`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RelativePose<T> {
    /// `x_ij` (m), along the follower's heading (the camera's optical axis).
    pub x: T,
    /// `y_ij` (m), to the follower's left.
    pub y: T,
    /// `theta_ij = theta_i - theta_j` (rad).
    pub theta: T,
}

impl<T: Real> RelativePose<T> {
    /// A relative pose from its components.
    pub fn new(x: T, y: T, theta: T) -> Self {
        Self { x, y, theta }
    }

    /// The relative pose of `leader` seen from `follower`, eq. (28).
    pub fn between(leader: &Pose<T>, follower: &Pose<T>) -> Self {
        let (s, c) = follower.theta.sin_cos();
        let dx = leader.x - follower.x;
        let dy = leader.y - follower.y;
        Self {
            x: c * dx + s * dy,
            y: -s * dx + c * dy,
            theta: leader.theta - follower.theta,
        }
    }

    /// The follower's pose that puts the leader at this relative pose (inverse of (28)).
    pub fn follower_pose(&self, leader: &Pose<T>) -> Pose<T> {
        let theta = leader.theta - self.theta;
        let (s, c) = theta.sin_cos();
        // r_j = r_i - R(theta_j)^T r_ij with R(theta) = [[c, s], [-s, c]].
        Pose {
            x: leader.x - (c * self.x - s * self.y),
            y: leader.y - (s * self.x + c * self.y),
            theta,
        }
    }

    /// The rate of the relative pose, eq. (29) with `theta_ij' = w_i - w_j`.
    pub fn rate(&self, b_i: T, w_i: T, b_j: T, w_j: T) -> Self {
        let (s, c) = self.theta.sin_cos();
        Self {
            x: b_i * c - b_j + self.y * w_j,
            y: b_i * s - self.x * w_j,
            theta: w_i - w_j,
        }
    }

    /// The position `r_ij = (x_ij, y_ij)`.
    pub fn position(&self) -> Vector2<T> {
        Vector2::new(self.x, self.y)
    }

    /// The normalised image coordinates `pi = [y_ij / x_ij, z_i / x_ij]` of a point at height
    /// `z_i` on the leader, or `None` when the point is not in front of the camera
    /// (`x_ij <= 0`, or a non-finite pose).
    pub fn image_point(&self, z_i: T) -> Option<Vector2<T>> {
        if is_finite(self.x) && is_finite(self.y) {
            self.image_point_of_finite(z_i)
        } else {
            None
        }
    }

    /// [`image_point`](Self::image_point) of a pose already known to be finite (the plant's
    /// output checks that first, for its own reason): `None` when `x_ij <= 0`.
    #[inline]
    pub(crate) fn image_point_of_finite(&self, z_i: T) -> Option<Vector2<T>> {
        (self.x > T::zero()).then(|| Vector2::new(self.y / self.x, z_i / self.x))
    }
}

/// The regressor `Phi(pi)` of (30), multiplying `[b_j, w_j]`:
/// `[[u v / z_i, -(1 + u^2)], [v^2 / z_i, -u v]]`, with `det Phi = v^2 / z_i`.
pub fn regressor<T: Real>(z_i: T, pi: &Vector2<T>) -> Matrix2<T> {
    let (u, v) = (pi[0], pi[1]);
    Matrix2::new(u * v / z_i, -(T::one() + u * u), v * v / z_i, -u * v)
}

/// The drift `alpha(pi, t)` of (30): `(v b_i / z_i) [sin th_ij - u cos th_ij, -v cos th_ij]`,
/// the image motion caused by the leader's own speed `b_i`.
pub fn drift<T: Real>(z_i: T, pi: &Vector2<T>, theta_ij: T, b_i: T) -> Vector2<T> {
    let (u, v) = (pi[0], pi[1]);
    let (s, c) = theta_ij.sin_cos();
    Vector2::new(s - u * c, -v * c) * (v * b_i / z_i)
}

/// The known shape of the drift bound (Sec. V.A): `alpha0(pi) = |v| sqrt(1 + u^2 + v^2)`, so
/// that `||alpha|| <= alpha0(pi) |b_i| / |z_i|`.
pub fn alpha0<T: Real>(pi: &Vector2<T>) -> T {
    let (u, v) = (pi[0], pi[1]);
    v.abs() * (T::one() + u * u + v * v).sqrt()
}

/// The image-plane rate of (30): `pi' = alpha(pi, t) + Phi(pi) [b_j, w_j]`, with `[b_j, w_j]`
/// the follower's actual velocities (in (30)'s notation, `beta Phi u` with `u` the command).
pub fn image_rate<T: Real>(
    z_i: T,
    pi: &Vector2<T>,
    theta_ij: T,
    b_i: T,
    v_j: &Vector2<T>,
) -> Vector2<T> {
    drift(z_i, pi, theta_ij, b_i) + regressor(z_i, pi) * v_j
}
