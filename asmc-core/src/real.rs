//! The scalar type every part of asmc is generic over.

use nalgebra::RealField;

/// A real scalar: `f32` or `f64`.
///
/// Sealed to the two IEEE types so that a scalar is itself a [`StateSpace`](crate::StateSpace)
/// (an adaptive gain is a state) without overlapping the impls for tuples and vectors.
pub trait Real: RealField + Copy + sealed::Sealed {}

impl Real for f32 {}
impl Real for f64 {}

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

/// Converts an `f64` constant into the scalar `T`.
///
/// Constants in the laws (`0.5`, `2`, ...) are written once in `f64` and converted here, so
/// every formula reads the same for `f32` and `f64`.
#[inline(always)]
pub fn c<T: Real>(x: f64) -> T {
    nalgebra::convert(x)
}

/// Converts a scalar back to `f64` (for reports, errors and metrics).
#[inline(always)]
pub fn to_f64<T: Real>(x: T) -> f64 {
    nalgebra::try_convert(x).unwrap_or(f64::NAN)
}

/// Whether `x` is neither NaN nor infinite.
#[inline(always)]
pub fn is_finite<T: Real>(x: T) -> bool {
    <T as nalgebra::ComplexField>::is_finite(&x)
}

/// The determinant by Gaussian elimination with partial pivoting (nalgebra's needs a
/// dimension bound that a generic `const N` cannot prove). Allocation-free.
pub fn determinant<T: Real, const N: usize>(m: &nalgebra::SMatrix<T, N, N>) -> T {
    let mut a = *m;
    let mut det = T::one();
    for col in 0..N {
        let mut piv = col;
        for r in col + 1..N {
            if a[(r, col)].abs() > a[(piv, col)].abs() {
                piv = r;
            }
        }
        if a[(piv, col)] == T::zero() {
            return T::zero();
        }
        if piv != col {
            a.swap_rows(piv, col);
            det = -det;
        }
        let p = a[(col, col)];
        det *= p;
        for r in col + 1..N {
            let f = a[(r, col)] / p;
            for k in col..N {
                let v = a[(col, k)];
                a[(r, k)] -= f * v;
            }
        }
    }
    det
}
