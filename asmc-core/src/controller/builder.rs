//! The typed builder of a [`Controller`]: parts given by name, a missing part a compile error,
//! the composition checked once at [`ControllerBuilder::build`].

use super::{Controller, ControllerParams};
use crate::error::ParamError;
use crate::gain::GainLaw;
use crate::map::ConstraintMap;
use crate::model::Model;
use crate::real::Real;
use crate::reference::{Reference, ZeroReference};
use crate::surface::SlidingSurface;
use crate::switching::Switching;
use nalgebra::SMatrix;

/// A part of a [`ControllerBuilder`] not given yet (the type parameter of a builder's missing
/// part; never named by a user, who starts with [`Controller::builder`]). It implements none of the parts' traits,
/// so [`ControllerBuilder::build`] does not exist (a compile error) until the sliding surface,
/// the gain law and the switching function are given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Missing;

/// Builds a [`Controller`] part by part: start with [`Controller::builder`]`(model, map)`, give
/// the [`surface`](Self::surface), the [`gain`](Self::gain) and the
/// [`switching`](Self::switching) (each checked against its trait where it is given), and
/// optionally a [`reference`](Self::reference) (default [`ZeroReference`]) and the structural
/// [`params`](Self::params) or just [`gamma`](Self::gamma) (default
/// [`ControllerParams::new`]); then [`build`](Self::build) checks the composition as
/// [`Controller::new`] does and returns a typed error naming the parameter.
///
/// A part left out is a compile error, not a run-time one:
///
/// ```compile_fail
/// use asmc_constraints::IdentityMap;
/// use asmc_core::{Controller, FnModel, LeakageGain};
/// use nalgebra::{Matrix2, Vector2};
/// let model = FnModel::new(|_x: &Vector2<f64>| Matrix2::identity(), |x: &Vector2<f64>| x.norm(), 0.5).unwrap();
/// // No surface and no switching: `build` does not exist for this builder.
/// let law = Controller::builder(model, IdentityMap)
///     .gain(LeakageGain::new(0.025, 500.0, 0.01).unwrap())
///     .build();
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerBuilder<T: Real, const N: usize, Mo, Ma, S, R, G, W> {
    model: Mo,
    map: Ma,
    surface: S,
    reference: R,
    gain: G,
    switching: W,
    params: ControllerParams<T, N>,
    gamma: Option<SMatrix<T, N, N>>,
}

impl<Mo, Ma> Controller<Mo, Ma, Missing, Missing, Missing, Missing, Missing> {
    /// Starts a typed builder over a model and a constraint map (law (9) is the leakage
    /// composition over the logistic box; over `IdentityMap`, law (19)):
    ///
    /// ```
    /// use asmc_constraints::LogisticBox;
    /// use asmc_core::{Controller, FeedbackController, FnModel, LeakageGain, PiSurface, Saturation};
    /// use nalgebra::{Matrix2, Vector2};
    /// let model = FnModel::new(|_x: &Vector2<f64>| Matrix2::identity(), |x: &Vector2<f64>| x.norm(), 0.5)?;
    /// let boxed = LogisticBox::new(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11))?;
    /// let law9 = Controller::builder(model, boxed)
    ///     .surface(PiSurface::new(Vector2::repeat(0.2), 1.0)?)
    ///     .gain(LeakageGain::new(0.025, 500.0, 0.01)?)
    ///     .switching(Saturation::new(0.1)?)
    ///     .gamma(Matrix2::identity() * 0.0005)
    ///     .build()?;
    /// let s = law9.initial_state(0.0, &Vector2::new(0.1, -0.05))?;
    /// assert_eq!(s.gain, 0.01);
    /// // A broken composition is a typed error naming the parameter:
    /// let bad = Controller::builder(law9.model().clone(), *law9.map())
    ///     .surface(*law9.surface())
    ///     .gain(*law9.gain())
    ///     .switching(*law9.switching())
    ///     .gamma(-Matrix2::identity())
    ///     .build();
    /// assert_eq!(bad.unwrap_err().name(), "Gamma");
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn builder<T: Real, const N: usize>(
        model: Mo,
        map: Ma,
    ) -> ControllerBuilder<T, N, Mo, Ma, Missing, ZeroReference, Missing, Missing>
    where
        Mo: Model<T, N>,
        Ma: ConstraintMap<T, N>,
    {
        ControllerBuilder {
            model,
            map,
            surface: Missing,
            reference: ZeroReference,
            gain: Missing,
            switching: Missing,
            params: ControllerParams::new(),
            gamma: None,
        }
    }
}

impl<T: Real, const N: usize, Mo, Ma, S, R, G, W> ControllerBuilder<T, N, Mo, Ma, S, R, G, W> {
    /// The sliding surface.
    pub fn surface<S2: SlidingSurface<T, N>>(
        self,
        surface: S2,
    ) -> ControllerBuilder<T, N, Mo, Ma, S2, R, G, W> {
        ControllerBuilder {
            model: self.model,
            map: self.map,
            surface,
            reference: self.reference,
            gain: self.gain,
            switching: self.switching,
            params: self.params,
            gamma: self.gamma,
        }
    }
    /// The reference `sigma` tracks (default [`ZeroReference`]).
    pub fn reference<R2: Reference<T, N>>(
        self,
        reference: R2,
    ) -> ControllerBuilder<T, N, Mo, Ma, S, R2, G, W> {
        ControllerBuilder {
            model: self.model,
            map: self.map,
            surface: self.surface,
            reference,
            gain: self.gain,
            switching: self.switching,
            params: self.params,
            gamma: self.gamma,
        }
    }
    /// The gain law.
    pub fn gain<G2: GainLaw<T, N>>(self, gain: G2) -> ControllerBuilder<T, N, Mo, Ma, S, R, G2, W> {
        ControllerBuilder {
            model: self.model,
            map: self.map,
            surface: self.surface,
            reference: self.reference,
            gain,
            switching: self.switching,
            params: self.params,
            gamma: self.gamma,
        }
    }
    /// The switching function.
    pub fn switching<W2: Switching<T, N>>(
        self,
        switching: W2,
    ) -> ControllerBuilder<T, N, Mo, Ma, S, R, G, W2> {
        ControllerBuilder {
            model: self.model,
            map: self.map,
            surface: self.surface,
            reference: self.reference,
            gain: self.gain,
            switching,
            params: self.params,
            gamma: self.gamma,
        }
    }
    /// The structural parameters (default [`ControllerParams::new`]); checked at
    /// [`build`](Self::build). A `Gamma` given by [`gamma`](Self::gamma) replaces theirs,
    /// whichever of the two is called first.
    pub fn params(mut self, params: ControllerParams<T, N>) -> Self {
        self.params = params;
        self
    }
    /// Sets `Gamma` of the structural parameters, before or after [`params`](Self::params)
    /// (the order does not matter: this `Gamma` is the one built); checked at
    /// [`build`](Self::build).
    ///
    /// ```
    /// use asmc_constraints::IdentityMap;
    /// use asmc_core::{Controller, ControllerParams, FnModel, LeakageGain, PiSurface, Saturation};
    /// use nalgebra::{Matrix2, Vector2};
    /// let model = FnModel::new(|_x: &Vector2<f64>| Matrix2::identity(), |x: &Vector2<f64>| x.norm(), 0.5)?;
    /// let parts = Controller::builder(model, IdentityMap)
    ///     .surface(PiSurface::new(Vector2::repeat(0.2), 1.0)?)
    ///     .gain(LeakageGain::new(0.025, 500.0, 0.01)?)
    ///     .switching(Saturation::new(0.1)?);
    /// let gamma = Matrix2::identity() * 0.0005;
    /// let a = parts.clone().gamma(gamma).params(ControllerParams::new()).build()?;
    /// let b = parts.params(ControllerParams::new()).gamma(gamma).build()?;
    /// assert_eq!(a.params().gamma, gamma);
    /// assert_eq!(a.params(), b.params());
    /// # Ok::<(), asmc_core::ParamError>(())
    /// ```
    pub fn gamma(mut self, gamma: SMatrix<T, N, N>) -> Self {
        self.gamma = Some(gamma);
        self
    }
}

impl<T: Real, const N: usize, Mo, Ma, S, R, G, W> ControllerBuilder<T, N, Mo, Ma, S, R, G, W>
where
    Mo: Model<T, N>,
    Ma: ConstraintMap<T, N>,
    S: SlidingSurface<T, N>,
    R: Reference<T, N>,
    G: GainLaw<T, N>,
    W: Switching<T, N>,
{
    /// The controller, checked as [`Controller::new`] checks one (`Gamma` symmetric positive
    /// semi-definite, `rcond_min` in `(0, 1)`, `beta_lo > 0` with
    /// [`InputScaling::InverseBetaLo`](crate::InputScaling::InverseBetaLo)).
    #[allow(clippy::type_complexity)] // the composed type, spelled once
    pub fn build(
        self,
    ) -> Result<Controller<Mo, Ma, S, R, G, W, ControllerParams<T, N>>, ParamError> {
        let params = match self.gamma {
            Some(gamma) => self.params.with_gamma(gamma),
            None => self.params,
        };
        Controller::new(
            self.model,
            self.map,
            self.surface,
            self.reference,
            self.gain,
            self.switching,
            params,
        )
    }
}
