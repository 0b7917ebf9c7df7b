//! Metrics of a run over a time window, from the samples a run records: RMSE and MAPE of an
//! error, the effort of the commands actually held, the constraint margin and the time in a
//! band.
//!
//! `no_std` and allocation-free: every metric reads an iterator of `(t, value)` samples
//! (build one from a slice of records with `.iter().map(..)`), generic over the scalar `T` and
//! the dimension `N`. A metric over a window with no sample is `None`, never a fabricated 0.
//!
//! ```
//! use asmc_core::metrics::{effort, rmse, Window};
//! use nalgebra::Vector2;
//! // Samples of a 10 Hz loop over [0, 1]: the error and the command at each sample.
//! let samples: Vec<(f64, Vector2<f64>)> =
//!     (0..=10).map(|k| (k as f64 / 10.0, Vector2::new(0.3, 0.4))).collect();
//! let w = Window::new(0.5, 1.0)?;
//! assert_eq!(rmse(&w, samples.iter().copied()), Some(0.5));
//! // Six samples in [0.5, 1]; the command computed at t = 1 (the run's end) is never held.
//! assert_eq!(effort(&w, samples.iter().copied()).unwrap()[0], (5.0f64 * 0.09).sqrt());
//! # Ok::<(), asmc_core::ParamError>(())
//! ```

use crate::error::ParamError;
use crate::real::{c, Real};
use crate::validate;
use nalgebra::SVector;

/// A closed time window `[start, end]`, with a tolerance for sample times that carry rounding
/// (a sample at `start - tolerance` is inside). `end` is also the time at which the commands
/// stop being held (the end of the run, for a window that ends the run): see [`effort`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window<T: Real> {
    start: T,
    end: T,
    tolerance: T,
}

impl<T: Real> Window<T> {
    /// `[start, end]` with no tolerance; `start`, `end` finite, `start <= end`.
    ///
    /// ```
    /// use asmc_core::metrics::Window;
    /// assert!(Window::new(100.0, 120.0).is_ok());
    /// assert_eq!(Window::new(2.0, 1.0).unwrap_err().name(), "end");
    /// ```
    pub fn new(start: T, end: T) -> Result<Self, ParamError> {
        validate::finite("start", start)?;
        validate::finite("end", end)?;
        if !(end >= start) {
            return Err(ParamError::new(
                "end",
                crate::real::to_f64(end),
                format_args!(">= start = {}", crate::real::to_f64(start)),
            ));
        }
        Ok(Self {
            start,
            end,
            tolerance: T::zero(),
        })
    }
    /// The same window with a tolerance `>= 0` on sample times.
    pub fn with_tolerance(mut self, tolerance: T) -> Result<Self, ParamError> {
        self.tolerance = validate::non_negative("tolerance", tolerance)?;
        Ok(self)
    }
    /// The start.
    pub fn start(&self) -> T {
        self.start
    }
    /// The end.
    pub fn end(&self) -> T {
        self.end
    }
    /// Whether a sample at `t` is in the window: `start - tol <= t <= end + tol`.
    pub fn contains(&self, t: T) -> bool {
        t >= self.start - self.tolerance && t <= self.end + self.tolerance
    }
    /// Whether a command computed at `t` is held within the window: `start - tol <= t < end -
    /// tol`. A command computed at `end` is never applied when `end` ends the run.
    pub fn holds(&self, t: T) -> bool {
        t >= self.start - self.tolerance && t < self.end - self.tolerance
    }
}

/// Whether `v` is NaN (the only value unequal to itself).
#[allow(clippy::eq_op)]
fn is_nan<T: Real>(v: T) -> bool {
    v != v
}

fn squared_norm<T: Real, const N: usize>(v: &SVector<T, N>) -> T {
    v.iter().fold(T::zero(), |a, x| a + *x * *x)
}

/// Root mean square of the error's Euclidean norm over the samples in the window,
/// `sqrt(sum_k ||e_k||^2 / n)`; `None` without a sample.
pub fn rmse<T: Real, const N: usize>(
    window: &Window<T>,
    errors: impl IntoIterator<Item = (T, SVector<T, N>)>,
) -> Option<T> {
    let (sum, n) = errors
        .into_iter()
        .filter(|(t, _)| window.contains(*t))
        .fold((T::zero(), 0usize), |(s, n), (_, e)| {
            (s + squared_norm(&e), n + 1)
        });
    (n > 0).then(|| (sum / c::<T>(n as f64)).sqrt())
}

/// Mean absolute percentage error **relative to one fixed scale** over the samples in the
/// window, `100 sum_k (||e_k|| / scale) / n`: every error is divided by the same `scale` (the
/// desired value's norm, say), not by the desired value at its own sample, so this is the
/// mean error as a percentage of `scale`. `Ok(None)` without a sample; `scale` must be finite
/// and `> 0` (a typed error naming `scale` otherwise). A NaN error gives a NaN result.
///
/// ```
/// use asmc_core::metrics::{mape_pct, Window};
/// use nalgebra::Vector2;
/// let w = Window::new(0.0, 1.0)?;
/// let s = [(0.0, Vector2::new(0.3, 0.4)), (1.0, Vector2::new(0.0, 0.1))];
/// assert_eq!(mape_pct(&w, s, 2.0)?, Some(100.0 * (0.25 + 0.05) / 2.0));
/// assert_eq!(mape_pct(&w, s, 0.0).unwrap_err().name(), "scale");
/// # Ok::<(), asmc_core::ParamError>(())
/// ```
pub fn mape_pct<T: Real, const N: usize>(
    window: &Window<T>,
    errors: impl IntoIterator<Item = (T, SVector<T, N>)>,
    scale: T,
) -> Result<Option<T>, ParamError> {
    validate::positive("scale", scale)?;
    let (sum, n) = errors
        .into_iter()
        .filter(|(t, _)| window.contains(*t))
        .fold((T::zero(), 0usize), |(s, n), (_, e)| {
            (s + squared_norm(&e).sqrt() / scale, n + 1)
        });
    Ok((n > 0).then(|| c::<T>(100.0) * sum / c::<T>(n as f64)))
}

/// The effort per channel: the Euclidean norm of the sequence of commands **actually held**
/// in the window, `sqrt(sum_k u_{k,i}^2)` over the samples with `start <= t_k < end`
/// ([`Window::holds`]). A command computed at `end` (the last sample of a run that ends
/// there) is never applied, so it is not counted. `None` without a held command.
pub fn effort<T: Real, const N: usize>(
    window: &Window<T>,
    commands: impl IntoIterator<Item = (T, SVector<T, N>)>,
) -> Option<SVector<T, N>> {
    let (sum, n) = commands
        .into_iter()
        .filter(|(t, _)| window.holds(*t))
        .fold((SVector::<T, N>::zeros(), 0usize), |(s, n), (_, u)| {
            (s + u.component_mul(&u), n + 1)
        });
    (n > 0).then(|| sum.map(|v| v.sqrt()))
}

/// The smallest distance to a wall over a run: where and how close.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margin<T: Real> {
    /// When it was smallest.
    pub t: T,
    /// On which channel.
    pub channel: usize,
    /// `min(x_i - lower_i, upper_i - x_i)`: positive inside the box, zero on a wall, negative
    /// outside.
    pub distance: T,
}

/// The constraint margin over the samples in the window: the smallest
/// `min(x_i - lower_i, upper_i - x_i)` over samples and channels, with the box of each sample
/// (a funnel moves: pass its bounds at that time). `None` without a sample. A NaN distance
/// (a NaN state or bound) is the answer wherever it occurs: the first one is returned, with
/// its time and channel, since no margin is known then.
pub fn constraint_margin<T: Real, const N: usize>(
    window: &Window<T>,
    samples: impl IntoIterator<Item = (T, SVector<T, N>, SVector<T, N>, SVector<T, N>)>,
) -> Option<Margin<T>> {
    let mut best: Option<Margin<T>> = None;
    for (t, x, lower, upper) in samples {
        if !window.contains(t) {
            continue;
        }
        for i in 0..N {
            let (below, above) = (x[i] - lower[i], upper[i] - x[i]);
            // `min` of nalgebra's scalars would drop a NaN: keep it explicitly.
            let d = if is_nan(below) || is_nan(above) {
                below + above
            } else {
                below.min(above)
            };
            if is_nan(d) {
                return Some(Margin {
                    t,
                    channel: i,
                    distance: d,
                });
            }
            if best.is_none_or(|b| d < b.distance) {
                best = Some(Margin {
                    t,
                    channel: i,
                    distance: d,
                });
            }
        }
    }
    best
}

/// The time the error's norm spent within `band` (finite, `>= 0`) in the window, reading the
/// samples as held (zero-order hold: sample `k` stands for `[t_k, t_{k+1})`, the last one
/// until the window's end). The last sample before the window is held into it: it stands for
/// `[start, t_first)` (for the whole window if no sample falls in it). Sample times must be
/// finite and non-decreasing (a typed error naming `t` otherwise); samples after the window
/// are not read. `Ok(None)` without a sample in or before the window. A NaN error norm in a
/// sample that is held in the window makes the result NaN.
///
/// ```
/// use asmc_core::metrics::{time_in_band, Window};
/// use nalgebra::Vector1;
/// let w = Window::new(1.0, 3.0)?;
/// // Held from t = 0 into the window: [1, 2) is inside the band, [2, 3] is not.
/// let s = [(0.0, Vector1::new(0.1)), (2.0, Vector1::new(5.0))];
/// assert_eq!(time_in_band(&w, s, 1.0)?, Some(1.0));
/// assert_eq!(time_in_band(&w, s, -1.0).unwrap_err().name(), "band");
/// let unsorted = [(2.0, Vector1::new(0.1)), (1.5, Vector1::new(0.1))];
/// assert_eq!(time_in_band(&w, unsorted, 1.0).unwrap_err().name(), "t");
/// # Ok::<(), asmc_core::ParamError>(())
/// ```
pub fn time_in_band<T: Real, const N: usize>(
    window: &Window<T>,
    errors: impl IntoIterator<Item = (T, SVector<T, N>)>,
    band: T,
) -> Result<Option<T>, ParamError> {
    validate::non_negative("band", band)?;
    // NaN when the norm is NaN: `inside` is then unknown.
    let status = |e: &SVector<T, N>| {
        let norm = squared_norm(e).sqrt();
        if is_nan(norm) {
            None
        } else {
            Some(norm <= band)
        }
    };
    let span = |inside: Option<bool>, from: T, to: T| match inside {
        Some(true) => to - from,
        Some(false) => T::zero(),
        None => c::<T>(f64::NAN),
    };
    let mut total = T::zero();
    let mut last_t: Option<T> = None;
    // The sample held at the latest time read: (its start in the window, its status).
    let mut held: Option<(T, Option<bool>)> = None;
    for (t, e) in errors {
        validate::finite("t", t)?;
        if let Some(before) = last_t {
            if !(t >= before) {
                return Err(ParamError::new(
                    "t",
                    crate::real::to_f64(t),
                    format_args!(
                        "non-decreasing sample times (after {})",
                        crate::real::to_f64(before)
                    ),
                ));
            }
        }
        last_t = Some(t);
        if t > window.end() + window.tolerance {
            break;
        }
        if window.contains(t) {
            if let Some((from, inside)) = held {
                total += span(inside, from, t);
            }
            held = Some((t, status(&e)));
        } else {
            // Before the window: held into it from its start.
            held = Some((window.start(), status(&e)));
        }
    }
    let Some((from, inside)) = held else {
        return Ok(None);
    };
    if window.end() > from {
        total += span(inside, from, window.end());
    }
    Ok(Some(total))
}
