//! Point features of a pinhole camera: the projection, the point interaction matrix of
//! Chaumette and Hutchinson (2006), the stacked `6 x 6` matrix of three points, and the typed
//! errors of the configurations where it cannot be used.

use asmc_core::real::{c, to_f64};
use asmc_core::Real;
use nalgebra::{Matrix2x6, Matrix6, SVector, Vector2, Vector3, Vector6};

/// The number of point features.
pub const POINTS: usize = 3;

/// The smallest depth (m) of a point in front of the camera that projects: a point at
/// `Z <= MIN_DEPTH` is behind the camera (or on its centre plane) and has no image.
pub const MIN_DEPTH: f64 = 1e-6;

/// The default smallest reciprocal condition number `1/(||L||_F ||L^{-1}||_F)` of the stacked
/// interaction matrix accepted by [`check_interaction`].
pub const RCOND_MIN: f64 = 1e-4;

/// The default smallest area of the image triangle of the three points (normalised image
/// units squared) below which they count as collinear.
pub const COLLINEAR_AREA_MIN: f64 = 1e-6;

/// `a > b`; false when either is NaN.
pub(crate) fn exceeds<T: PartialOrd>(a: T, b: T) -> bool {
    a > b
}

/// `a >= b`; false when either is NaN.
pub(crate) fn reaches<T: PartialOrd>(a: T, b: T) -> bool {
    a >= b
}

/// Why a configuration of the camera and its three points cannot be servoed on.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum IbvsError {
    /// A point is behind the camera or on its centre plane (`Z <= MIN_DEPTH`): no image.
    #[error("point {point} is behind the camera: depth Z = {depth} must be > {MIN_DEPTH}")]
    BehindCamera {
        /// Which point (0, 1, 2).
        point: usize,
        /// Its depth `Z` in the camera frame (m).
        depth: f64,
    },
    /// The three image points are (nearly) collinear: the stacked interaction matrix is
    /// singular (three collinear 3-D points, or the camera centre in their plane).
    #[error("image points are collinear: triangle area {area} must be >= {area_min}")]
    Collinear {
        /// Area of the image triangle.
        area: f64,
        /// The smallest accepted area.
        area_min: f64,
    },
    /// The stacked interaction matrix is singular or too ill-conditioned to invert.
    #[error("interaction matrix is singular: reciprocal condition {rcond} must be >= {rcond_min}")]
    Singular {
        /// `1/(||L||_F ||L^{-1}||_F)` (0 when not invertible).
        rcond: f64,
        /// The smallest accepted value.
        rcond_min: f64,
    },
    /// A feature coordinate is outside the field-of-view box.
    #[error("feature coordinate s[{index}] = {value} is outside the image box ({lower}, {upper})")]
    OutsideImage {
        /// Index into `s` (`2 i` is point `i`'s `x`, `2 i + 1` its `y`).
        index: usize,
        /// The coordinate.
        value: f64,
        /// The box's lower bound.
        lower: f64,
        /// The box's upper bound.
        upper: f64,
    },
}

/// The normalised image point `(x, y) = (X/Z, Y/Z)` of a camera-frame point, or
/// [`IbvsError::BehindCamera`] (naming `index`) when `Z <= MIN_DEPTH`.
///
/// ```
/// use asmc_plants::ibvs::project;
/// use nalgebra::Vector3;
/// let p = project(0, &Vector3::new(0.2, -0.1, 2.0)).unwrap();
/// assert_eq!((p[0], p[1]), (0.1, -0.05));
/// assert!(project(0, &Vector3::new(0.0, 0.0, -1.0)).is_err());
/// ```
pub fn project<T: Real>(index: usize, point_camera: &Vector3<T>) -> Result<Vector2<T>, IbvsError> {
    let z = point_camera[2];
    if !exceeds(z, c(MIN_DEPTH)) {
        return Err(IbvsError::BehindCamera {
            point: index,
            depth: to_f64(z),
        });
    }
    Ok(Vector2::new(point_camera[0] / z, point_camera[1] / z))
}

/// The interaction matrix of one point feature `(x, y)` at depth `Z` (Chaumette and
/// Hutchinson, "Visual servo control part I", 2006, eq. (11)):
///
/// ```text
/// L = [ -1/Z    0    x/Z    x y    -(1 + x^2)    y ]
///     [   0   -1/Z   y/Z  1 + y^2    -x y       -x ]
/// ```
///
/// so that `(x, y)' = L [v; omega]` for the camera twist `(v, omega)` in the camera frame and
/// a static point. `Z` is not checked here (see [`stacked_interaction`]).
pub fn point_interaction<T: Real>(x: T, y: T, z: T) -> Matrix2x6<T> {
    let one = T::one();
    let iz = one / z;
    Matrix2x6::new(
        -iz,
        T::zero(),
        x * iz,
        x * y,
        -(one + x * x),
        y,
        T::zero(),
        -iz,
        y * iz,
        one + y * y,
        -x * y,
        -x,
    )
}

/// The area of the image triangle of the three points of `s`.
pub fn image_triangle_area<T: Real>(s: &Vector6<T>) -> T {
    let (ax, ay) = (s[2] - s[0], s[3] - s[1]);
    let (bx, by) = (s[4] - s[0], s[5] - s[1]);
    (ax * by - ay * bx).abs() * c(0.5)
}

/// The stacked interaction matrix `Phi(s) = [L_1; L_2; L_3]` of the three points of
/// `s = [x_1, y_1, x_2, y_2, x_3, y_3]` at depths `z`, refusing a depth `<= MIN_DEPTH`
/// ([`IbvsError::BehindCamera`]). Singularity is checked by [`check_interaction`].
///
/// ```
/// use asmc_plants::ibvs::stacked_interaction;
/// use nalgebra::{Vector3, Vector6};
/// let s = Vector6::new(-0.15, -0.1, 0.15, -0.1, 0.0, 0.15);
/// let l = stacked_interaction(&s, &Vector3::new(1.0, 1.0, 1.0)).unwrap();
/// assert_eq!(l[(0, 0)], -1.0);
/// assert!(stacked_interaction(&s, &Vector3::new(1.0, 0.0, 1.0)).is_err());
/// ```
pub fn stacked_interaction<T: Real>(
    s: &Vector6<T>,
    z: &Vector3<T>,
) -> Result<Matrix6<T>, IbvsError> {
    let mut l = Matrix6::zeros();
    for i in 0..POINTS {
        if !exceeds(z[i], c(MIN_DEPTH)) {
            return Err(IbvsError::BehindCamera {
                point: i,
                depth: to_f64(z[i]),
            });
        }
        l.fixed_view_mut::<2, 6>(2 * i, 0)
            .copy_from(&point_interaction(s[2 * i], s[2 * i + 1], z[i]));
    }
    Ok(l)
}

/// The reciprocal condition estimate `1/(||L||_F ||L^{-1}||_F)` (0 when not invertible), the
/// measure `asmc_core::model::invert_regressor` applies.
pub fn reciprocal_condition<T: Real, const K: usize>(l: &nalgebra::SMatrix<T, K, K>) -> T {
    match l.try_inverse() {
        Some(inv) => {
            let r = T::one() / (l.norm() * inv.norm());
            if asmc_core::real::is_finite(r) {
                r
            } else {
                T::zero()
            }
        }
        None => T::zero(),
    }
}

/// Checks that the features `s` at depths `z` can be servoed on: every depth
/// `> MIN_DEPTH`, the image triangle's area `>= area_min`, and the stacked interaction
/// matrix's reciprocal condition `>= rcond_min`. Returns the matrix.
///
/// ```
/// use asmc_plants::ibvs::{check_interaction, IbvsError, COLLINEAR_AREA_MIN, RCOND_MIN};
/// use nalgebra::{Vector3, Vector6};
/// let z = Vector3::new(1.0, 1.0, 1.0);
/// let good = Vector6::new(-0.15, -0.1, 0.15, -0.1, 0.0, 0.15);
/// assert!(check_interaction(&good, &z, COLLINEAR_AREA_MIN, RCOND_MIN).is_ok());
/// let line = Vector6::new(-0.1, 0.0, 0.0, 0.0, 0.1, 0.0);
/// assert!(matches!(
///     check_interaction(&line, &z, COLLINEAR_AREA_MIN, RCOND_MIN),
///     Err(IbvsError::Collinear { .. })
/// ));
/// ```
pub fn check_interaction<T: Real>(
    s: &Vector6<T>,
    z: &Vector3<T>,
    area_min: f64,
    rcond_min: f64,
) -> Result<Matrix6<T>, IbvsError> {
    let l = stacked_interaction(s, z)?;
    let area = to_f64(image_triangle_area(s));
    if !reaches(area, area_min) {
        return Err(IbvsError::Collinear { area, area_min });
    }
    let rcond = to_f64(reciprocal_condition(&l));
    if !reaches(rcond, rcond_min) {
        return Err(IbvsError::Singular { rcond, rcond_min });
    }
    Ok(l)
}

/// Checks that every coordinate of `s` is strictly inside `lower < s < upper` (per point,
/// `lower`/`upper` on `(x, y)`).
pub fn check_in_image<T: Real>(
    s: &Vector6<T>,
    lower: &Vector2<T>,
    upper: &Vector2<T>,
) -> Result<(), IbvsError> {
    for k in 0..2 * POINTS {
        let (lo, hi) = (lower[k % 2], upper[k % 2]);
        if !(s[k] > lo && s[k] < hi) {
            return Err(IbvsError::OutsideImage {
                index: k,
                value: to_f64(s[k]),
                lower: to_f64(lo),
                upper: to_f64(hi),
            });
        }
    }
    Ok(())
}

/// The per-coordinate box of `s` from a per-point image box: `[lo_x, lo_y, lo_x, ...]`.
pub fn stacked_box<T: Real>(corner: &Vector2<T>) -> SVector<T, 6> {
    Vector6::new(
        corner[0], corner[1], corner[0], corner[1], corner[0], corner[1],
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Vector3};

    /// Features and depths of world points `pts` seen from a camera at `p` with attitude `r`.
    fn features(
        r: &Rotation3<f64>,
        p: &Vector3<f64>,
        pts: &[Vector3<f64>; 3],
    ) -> (Vector6<f64>, Vector3<f64>) {
        let mut s = Vector6::zeros();
        let mut z = Vector3::zeros();
        for i in 0..3 {
            let xc = r.inverse() * (pts[i] - p);
            let im = project(i, &xc).unwrap();
            s[2 * i] = im[0];
            s[2 * i + 1] = im[1];
            z[i] = xc[2];
        }
        (s, z)
    }

    /// A small deterministic generator (xorshift) for the random poses.
    fn next(state: &mut u64) -> f64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }

    #[test]
    fn interaction_matrix_matches_finite_differences_of_the_projection() {
        let pts = [
            Vector3::new(-0.15, -0.1, 0.0),
            Vector3::new(0.15, -0.1, 0.0),
            Vector3::new(0.0, 0.15, 0.0),
        ];
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..50 {
            let p = Vector3::new(
                0.2 * next(&mut seed),
                0.2 * next(&mut seed),
                -1.0 + 0.3 * next(&mut seed),
            );
            let r = Rotation3::from_scaled_axis(Vector3::new(
                0.3 * next(&mut seed),
                0.3 * next(&mut seed),
                0.6 * next(&mut seed),
            ));
            let (s, z) = features(&r, &p, &pts);
            let l = stacked_interaction(&s, &z).unwrap();
            // Each column: move the camera along one twist direction for h (in its own
            // frame: p' = R v, R' = R [omega]x), central difference of the features.
            let h = 1e-6;
            for j in 0..6 {
                let mut tw = Vector6::zeros();
                tw[j] = 1.0;
                let step = |sign: f64| {
                    let v = Vector3::new(tw[0], tw[1], tw[2]) * (sign * h);
                    let w = Vector3::new(tw[3], tw[4], tw[5]) * (sign * h);
                    let r2 = r * Rotation3::from_scaled_axis(w);
                    let p2 = p + r * v;
                    features(&r2, &p2, &pts).0
                };
                let col = (step(1.0) - step(-1.0)) / (2.0 * h);
                for k in 0..6 {
                    let err = (col[k] - l[(k, j)]).abs();
                    assert!(
                        err < 1e-6 * (1.0 + l[(k, j)].abs()),
                        "L[{k},{j}] = {} vs finite difference {}",
                        l[(k, j)],
                        col[k]
                    );
                }
            }
        }
    }

    #[test]
    fn singular_configurations_are_refused() {
        let z = Vector3::new(1.0, 1.0, 1.0);
        // Behind the camera.
        let s = Vector6::new(-0.15, -0.1, 0.15, -0.1, 0.0, 0.15);
        assert_eq!(
            check_interaction(&s, &Vector3::new(1.0, 1.0, -0.5), 1e-6, 1e-4).unwrap_err(),
            IbvsError::BehindCamera {
                point: 2,
                depth: -0.5
            }
        );
        assert!(project(1, &Vector3::new(0.1, 0.1, 0.0)).is_err());
        // Collinear image points (three collinear 3-D points, or the camera in their plane).
        let line = Vector6::new(-0.1, -0.1, 0.0, 0.0, 0.1, 0.1);
        assert!(matches!(
            check_interaction(&line, &z, 1e-6, 1e-4),
            Err(IbvsError::Collinear { .. })
        ));
        // Collinear features are singular even when the area check is switched off.
        assert!(matches!(
            check_interaction(&line, &z, 0.0, 1e-4),
            Err(IbvsError::Singular { .. })
        ));
        // A NaN feature is refused, not passed on.
        let nan = Vector6::new(f64::NAN, -0.1, 0.15, -0.1, 0.0, 0.15);
        assert!(check_interaction(&nan, &z, 1e-6, 1e-4).is_err());
        // A good configuration passes and is well conditioned.
        let l = check_interaction(&s, &z, 1e-6, 1e-4).unwrap();
        assert!(reciprocal_condition(&l) > 1e-3);
    }

    #[test]
    fn the_image_box_is_checked_per_coordinate() {
        let lo = Vector2::new(-0.4, -0.3);
        let hi = Vector2::new(0.4, 0.3);
        let s = Vector6::new(-0.15, -0.1, 0.15, -0.1, 0.0, 0.15);
        assert!(check_in_image(&s, &lo, &hi).is_ok());
        let mut out = s;
        out[5] = 0.3;
        assert_eq!(
            check_in_image(&out, &lo, &hi).unwrap_err(),
            IbvsError::OutsideImage {
                index: 5,
                value: 0.3,
                lower: -0.3,
                upper: 0.3
            }
        );
    }
}
