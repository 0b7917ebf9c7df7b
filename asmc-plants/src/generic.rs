//! A generic perturbed first-order plant, eq. (1): `x' = alpha(x, t) + beta(x, t) Phi(x) u`.

use asmc_core::real::{is_finite, to_f64};
use asmc_core::{OutputLost, OutputRateError, ParamError, Plant, Real, StateSpace};
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

/// The state of a [`PerturbedPlant`]: `x` (continuous) and the latched command `u` (discrete,
/// carried unchanged by integrators).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerturbedState<T: Real, const N: usize> {
    /// The controlled state `x`.
    pub x: SVector<T, N>,
    /// The command currently held.
    pub u: SVector<T, N>,
}

impl<T: Real, const N: usize> PerturbedState<T, N> {
    /// State `x` with a zero command.
    pub fn new(x: SVector<T, N>) -> Self {
        Self {
            x,
            u: SVector::zeros(),
        }
    }
}

impl<T: Real, const N: usize> StateSpace<T> for PerturbedState<T, N> {
    fn axpy(&self, h: T, d: &Self) -> Self {
        Self {
            x: self.x + d.x * h,
            u: self.u,
        }
    }
    fn accumulate_error(&self, err: &Self, other: &Self, atol: T, rtol: T, acc: &mut (T, usize)) {
        self.x.accumulate_error(&err.x, &other.x, atol, rtol, acc);
    }
    fn is_finite(&self) -> bool {
        self.x.iter().all(|v| is_finite(*v))
    }
}

/// An open box `lower < x < upper` outside which a plant's output is lost.
///
/// Serialised as its [`OpenBoxSpec`]: deserialising goes through [`OpenBox::new`]'s checks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "OpenBoxSpec<T, N>", into = "OpenBoxSpec<T, N>")]
#[serde(bound(
    serialize = "T: Real + Serialize",
    deserialize = "T: Real + Deserialize<'de>"
))]
pub struct OpenBox<T: Real, const N: usize> {
    lower: SVector<T, N>,
    upper: SVector<T, N>,
}

/// The serialised form of an [`OpenBox`]: its constructor's arguments.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound(
    serialize = "T: Real + Serialize",
    deserialize = "T: Real + Deserialize<'de>"
))]
pub struct OpenBoxSpec<T: Real, const N: usize> {
    /// Lower bounds.
    pub lower: SVector<T, N>,
    /// Upper bounds.
    pub upper: SVector<T, N>,
}

impl<T: Real, const N: usize> TryFrom<OpenBoxSpec<T, N>> for OpenBox<T, N> {
    type Error = ParamError;
    fn try_from(s: OpenBoxSpec<T, N>) -> Result<Self, ParamError> {
        OpenBox::new(s.lower, s.upper)
    }
}

impl<T: Real, const N: usize> From<OpenBox<T, N>> for OpenBoxSpec<T, N> {
    fn from(b: OpenBox<T, N>) -> Self {
        Self {
            lower: b.lower,
            upper: b.upper,
        }
    }
}

impl<T: Real, const N: usize> OpenBox<T, N> {
    /// The box `(lower, upper)`; requires finite bounds with `lower < upper` componentwise.
    ///
    /// ```
    /// use asmc_plants::OpenBox;
    /// use nalgebra::Vector2;
    /// let b = OpenBox::new(Vector2::new(-1.0, -1.0), Vector2::new(1.0, 2.0)).unwrap();
    /// assert!(b.contains(&Vector2::new(0.0, 1.9)));
    /// assert!(!b.contains(&Vector2::new(0.0, 2.0)));
    /// assert_eq!(OpenBox::new(Vector2::new(1.0, 0.0), Vector2::new(1.0, 1.0)).unwrap_err().name, "upper[0]");
    /// ```
    pub fn new(lower: SVector<T, N>, upper: SVector<T, N>) -> Result<Self, ParamError> {
        for k in 0..N {
            if !is_finite(lower[k]) {
                return Err(ParamError::new(
                    format!("lower[{k}]"),
                    to_f64(lower[k]),
                    "finite",
                ));
            }
            if !(is_finite(upper[k]) && upper[k] > lower[k]) {
                return Err(ParamError::new(
                    format!("upper[{k}]"),
                    to_f64(upper[k]),
                    format!("finite and > lower[{k}] = {}", to_f64(lower[k])),
                ));
            }
        }
        Ok(Self { lower, upper })
    }

    /// Whether `lower < x < upper` (false for NaN).
    pub fn contains(&self, x: &SVector<T, N>) -> bool {
        (0..N).all(|k| x[k] > self.lower[k] && x[k] < self.upper[k])
    }

    /// Lower corner.
    pub fn lower(&self) -> SVector<T, N> {
        self.lower
    }

    /// Upper corner.
    pub fn upper(&self) -> SVector<T, N> {
        self.upper
    }
}

/// The perturbed plant (1), `x' = alpha(x, t) + beta(x, t) Phi(x) u`, from closures: the truth
/// whose known part (`Phi`, and bounds on `alpha` and `beta`) a [`asmc_core::Model`] describes.
///
/// The command is held (zero-order) and acts without memory.
#[derive(Clone, Copy)]
pub struct PerturbedPlant<T: Real, const N: usize, A, B, P> {
    alpha: A,
    beta: B,
    phi: P,
    output_box: Option<OpenBox<T, N>>,
}

impl<T: Real, const N: usize, A, B, P> core::fmt::Debug for PerturbedPlant<T, N, A, B, P> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("PerturbedPlant")
            .field("output_box", &self.output_box)
            .finish_non_exhaustive()
    }
}

impl<T, const N: usize, A, B, P> PerturbedPlant<T, N, A, B, P>
where
    T: Real,
    A: Fn(&SVector<T, N>, T) -> SVector<T, N>,
    B: Fn(&SVector<T, N>, T) -> T,
    P: Fn(&SVector<T, N>) -> SMatrix<T, N, N>,
{
    /// The plant with drift `alpha(x, t)`, gain `beta(x, t)` and regressor `Phi(x)`.
    ///
    /// ```
    /// use asmc_core::Plant;
    /// use asmc_plants::{PerturbedPlant, PerturbedState};
    /// use nalgebra::{Matrix2, Vector2};
    /// let plant = PerturbedPlant::new(
    ///     |x: &Vector2<f64>, t: f64| Vector2::new(x[1], t.sin()),
    ///     |_x: &Vector2<f64>, _t: f64| 0.8,
    ///     |_x: &Vector2<f64>| Matrix2::identity() * 2.0,
    /// );
    /// let s = plant.apply_command(0.0, &PerturbedState::new(Vector2::new(1.0, 3.0)), &Vector2::new(1.0, 0.0));
    /// let d = plant.derivative(0.0, &s);
    /// assert_eq!(d.x, Vector2::new(3.0 + 1.6, 0.0));
    /// ```
    pub fn new(alpha: A, beta: B, phi: P) -> Self {
        Self {
            alpha,
            beta,
            phi,
            output_box: None,
        }
    }

    /// The same plant, with its output lost outside `b`.
    pub fn with_output_box(self, b: OpenBox<T, N>) -> Self {
        Self {
            output_box: Some(b),
            ..self
        }
    }

    /// The output box, if any.
    pub fn output_box(&self) -> Option<&OpenBox<T, N>> {
        self.output_box.as_ref()
    }

    /// `alpha(x, t)`.
    pub fn alpha(&self, x: &SVector<T, N>, t: T) -> SVector<T, N> {
        (self.alpha)(x, t)
    }

    /// `beta(x, t)`.
    pub fn beta(&self, x: &SVector<T, N>, t: T) -> T {
        (self.beta)(x, t)
    }

    /// `Phi(x)`.
    pub fn phi(&self, x: &SVector<T, N>) -> SMatrix<T, N, N> {
        (self.phi)(x)
    }
}

impl<T, const N: usize, A, B, P> Plant<T, N> for PerturbedPlant<T, N, A, B, P>
where
    T: Real,
    A: Fn(&SVector<T, N>, T) -> SVector<T, N>,
    B: Fn(&SVector<T, N>, T) -> T,
    P: Fn(&SVector<T, N>) -> SMatrix<T, N, N>,
{
    type State = PerturbedState<T, N>;

    fn derivative(&self, t: T, s: &Self::State) -> Self::State {
        let x = &s.x;
        PerturbedState {
            x: (self.alpha)(x, t) + (self.phi)(x) * s.u * (self.beta)(x, t),
            u: s.u,
        }
    }

    fn apply_command(&self, _t: T, s: &Self::State, u: &SVector<T, N>) -> Self::State {
        PerturbedState { x: s.x, u: *u }
    }

    fn output(&self, _t: T, s: &Self::State) -> Result<SVector<T, N>, OutputLost> {
        match &self.output_box {
            Some(b) if !b.contains(&s.x) => Err(OutputLost {
                reason: "state left the open output box",
            }),
            _ => Ok(s.x),
        }
    }

    /// `xdot` of (1) under the latched `u`: the `x` part of [`Plant::derivative`].
    fn output_rate(&self, t: T, s: &Self::State) -> Result<SVector<T, N>, OutputRateError> {
        self.output(t, s)?;
        Ok(self.derivative(t, s).x)
    }
}
