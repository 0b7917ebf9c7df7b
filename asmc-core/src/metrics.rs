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

/// Mean absolute percentage error over the samples in the window,
/// `100 sum_k (||e_k|| / scale) / n` with `scale > 0` the magnitude the error is relative to
/// (the desired value's norm); `None` without a sample.
pub fn mape_pct<T: Real, const N: usize>(
    window: &Window<T>,
    errors: impl IntoIterator<Item = (T, SVector<T, N>)>,
    scale: T,
) -> Option<T> {
    let (sum, n) = errors
        .into_iter()
        .filter(|(t, _)| window.contains(*t))
        .fold((T::zero(), 0usize), |(s, n), (_, e)| {
            (s + squared_norm(&e).sqrt() / scale, n + 1)
        });
    (n > 0).then(|| c::<T>(100.0) * sum / c::<T>(n as f64))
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
/// (a funnel moves: pass its bounds at that time). `None` without a sample.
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
            let d = (x[i] - lower[i]).min(upper[i] - x[i]);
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

/// The time the error's norm spent within `band` in the window, reading the samples as held
/// (zero-order hold: sample `k` stands for `[t_k, t_{k+1})`, the last one until the window's
/// end). Samples in time order. `None` without a sample.
pub fn time_in_band<T: Real, const N: usize>(
    window: &Window<T>,
    errors: impl IntoIterator<Item = (T, SVector<T, N>)>,
    band: T,
) -> Option<T> {
    let mut total = T::zero();
    let mut previous: Option<(T, bool)> = None;
    for (t, e) in errors.into_iter().filter(|(t, _)| window.contains(*t)) {
        if let Some((t0, inside)) = previous {
            if inside {
                total += t - t0;
            }
        }
        previous = Some((t, squared_norm(&e).sqrt() <= band));
    }
    let (t_last, inside) = previous?;
    if inside && window.end() > t_last {
        total += window.end() - t_last;
    }
    Some(total)
}
