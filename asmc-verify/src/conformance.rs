//! The constraint-map contract as a test a user runs on their own map: [`check_map`] over a
//! grid of points and times, or [`check_point`] at one point (inside a proptest of their own).
//!
//! The contract is stated once, on `asmc_core::ConstraintMap`; what is checked here, at every
//! point `(zeta, t)` ([`MapRule`] names each rule in an error):
//!
//! - **inverse pair**: `x = to_constrained(zeta, t)` is finite, inside the set (`contains`, and
//!   strictly inside `bounds(t)` when the map has them), and `to_unconstrained(x, t)` gives
//!   `zeta` back (within `rtol (1 + |zeta_k|)` per channel, after the rounding of `x` itself:
//!   a point whose `x` rounds onto a wall is skipped, see [`MapConformance::saturated`]; an
//!   `x` beyond a wall by more than a few ulps is [`MapRule::ImageInside`]);
//!   a point on a wall of `bounds(t)`, or beyond one by a quarter of the width, is refused by
//!   `to_unconstrained`;
//! - **Jacobian**: `jacobian(zeta, t)_k` is `dx_k/dzeta_k` (central difference), and
//!   `dx_j/dzeta_k = 0` for `j != k` (componentwise);
//! - **monotone**: `jacobian_k > 0`, finite;
//! - **time derivative**: `time_derivative(zeta, t)` is `dx/dt` at fixed `zeta` (central
//!   difference in `t`);
//! - **origin**: `to_constrained(origin(t), t) = 0`;
//! - **uncertainty gain and scale**: `uncertainty_gain_k > 0`, finite, and
//!   `1/(jacobian_k uncertainty_gain_k) <= s (1 + rtol)` with `s` the map's
//!   [`PerturbationScale`]: the perturbation reaches the `zeta` dynamics as
//!   `J^{-1} alpha = g (D alpha)`, `|D_k| <= s`, which is what `q* = s alpha_bar + ...` of
//!   reading 3 assumes. A scale that is too small is refused (it would make the certificates'
//!   `q*` too small); one that is larger than needed is reported ([`MapConformance::scale_needed`]).
//!
//! Whether the origin is constant (the certificates' `sigma_rate` assumes it) is reported
//! ([`MapConformance::origin_constant`]), not required: the trait allows a moving `zeta0(t)`.
//!
//! ```
//! use asmc_constraints::LogisticBox;
//! use asmc_verify::conformance::{check_map, ConformanceConfig};
//! use nalgebra::Vector2;
//! let bx = LogisticBox::new(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11)).unwrap();
//! let r = check_map(&bx, &ConformanceConfig::for_scalar::<f64>()).unwrap();
//! assert!(r.origin_constant && r.points > 0);
//! // J g = lambda: the scale the box needs is the one it claims, 1/min lambda (to rounding).
//! assert!((r.scale_needed / r.scale_claimed - 1.0).abs() < 1e-12);
//! ```

use crate::certificate::PerturbationScale;
use asmc_core::real::{c, to_f64};
use asmc_core::{validate, ConstraintMap, ParamError, Real};
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// Where [`check_map`] looks, and how close is close enough.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConformanceConfig {
    /// The times checked.
    pub times: Vec<f64>,
    /// The values each `zeta_k` takes; the points are `zeta_k = values[(i + 3k) mod len]` for
    /// every `i` (so the channels take different values at one point), plus the origin.
    pub zeta_values: Vec<f64>,
    /// Relative tolerance of the round trip and the origin.
    pub rtol: f64,
    /// Relative tolerance of the finite-difference Jacobian and time derivative.
    pub fd_rtol: f64,
}

impl ConformanceConfig {
    /// Times `0, 0.5, 2, 10, 40`, `zeta_k` in `-8 .. 8` (9 values), tolerances from the
    /// scalar's precision: `rtol = 1e4 eps` (`2e-12` for `f64`, `1e-3` for `f32`) and
    /// `fd_rtol = 1e-6` (`f64`) or `3e-3` (`f32`). The difference's rounding (about
    /// `eps^(2/3)` relative) is allowed for separately; `fd_rtol` bounds its truncation
    /// `(h^2/6) |x'''/x'|`, `h = eps^(1/3) (1 + |zeta|)`: for `f32` at most about `1e-3` on
    /// this grid for `|x'''/x'| <= 4`, with a margin of 3. The shipped maps and a tanh box pass
    /// in `f32` with any `fd_rtol >= 1e-7`; a Jacobian 1 % off is refused.
    ///
    /// ```
    /// let cfg = asmc_verify::conformance::ConformanceConfig::for_scalar::<f32>();
    /// assert!(cfg.rtol > 1e-4 && cfg.fd_rtol > 1e-3);
    /// ```
    pub fn for_scalar<T: Real>() -> Self {
        let eps = to_f64(T::default_epsilon());
        Self {
            times: vec![0.0, 0.5, 2.0, 10.0, 40.0],
            zeta_values: vec![-8.0, -3.0, -1.0, -0.3, 0.1, 0.4, 1.5, 4.0, 8.0],
            rtol: 1e4 * eps,
            fd_rtol: if eps < 1e-10 { 1e-6 } else { 3e-3 },
        }
    }
}

/// A rule of the map contract (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MapRule {
    /// `to_constrained` gave a non-finite `x`.
    FiniteImage,
    /// `to_constrained` gave an `x` outside the set (`contains` or `bounds`).
    ImageInside,
    /// `to_unconstrained(to_constrained(zeta))` is not `zeta`.
    RoundTrip,
    /// A point on or beyond a wall of `bounds(t)` was accepted.
    WallRefused,
    /// The Jacobian's diagonal is not `dx_k/dzeta_k`.
    JacobianDiagonal,
    /// `x_j` depends on `zeta_k`, `j != k`: the map is not componentwise.
    Componentwise,
    /// The Jacobian's diagonal is not positive and finite.
    Monotone,
    /// `time_derivative` is not `dx/dt` at fixed `zeta`.
    TimeDerivative,
    /// `to_constrained(origin(t), t)` is not `0`.
    Origin,
    /// The uncertainty gain is not positive and finite.
    UncertaintyGainPositive,
    /// `1/(J_k g_k)` exceeds the map's perturbation scale.
    Scale,
}

/// A broken rule: where, which channel, what was expected and what the map gave.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, thiserror::Error)]
#[error(
    "map contract ({rule:?}) broken at t = {t}, zeta = {zeta:?}, channel {component}: expected {expected}, got {got}"
)]
pub struct MapContractViolation {
    /// The rule.
    pub rule: MapRule,
    /// Time.
    pub t: f64,
    /// The point.
    pub zeta: Vec<f64>,
    /// The channel.
    pub component: usize,
    /// What the contract requires (a value, or a bound for inequalities).
    pub expected: f64,
    /// What the map gave.
    pub got: f64,
}

/// Why [`check_map`] did not pass a map: its settings check nothing, or the map broke a rule.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConformanceError {
    /// The settings are invalid (no times, no `zeta` values, a tolerance not positive and
    /// finite): a grid without points would pass any map.
    #[error(transparent)]
    Config(#[from] ParamError),
    /// The map broke a rule of the contract.
    #[error(transparent)]
    Contract(#[from] MapContractViolation),
}

impl ConformanceError {
    /// The broken rule, when the map broke one.
    pub fn violation(&self) -> Option<&MapContractViolation> {
        match self {
            Self::Contract(v) => Some(v),
            Self::Config(_) => None,
        }
    }
}

impl ConformanceConfig {
    /// Checks the settings: at least one time and one `zeta` value, all finite, and
    /// tolerances positive and finite.
    ///
    /// ```
    /// let mut cfg = asmc_verify::conformance::ConformanceConfig::for_scalar::<f64>();
    /// assert!(cfg.validate().is_ok());
    /// cfg.times.clear();
    /// assert_eq!(cfg.validate().unwrap_err().name(), "times");
    /// ```
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, values) in [("times", &self.times), ("zeta_values", &self.zeta_values)] {
            if values.is_empty() {
                return Err(ParamError::new(name, "[]", "at least one value"));
            }
            for &v in values.iter() {
                validate::finite(name, v)?;
            }
        }
        validate::positive("rtol", self.rtol)?;
        validate::positive("fd_rtol", self.fd_rtol)?;
        Ok(())
    }
}

/// What [`check_map`] saw of a conforming map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapConformance {
    /// Points `(zeta, t)` checked.
    pub points: usize,
    /// Points skipped because `x` rounds onto a wall (the round trip cannot hold there).
    pub saturated: usize,
    /// The largest `1/(J_k g_k)` seen: the smallest scale the map could claim.
    pub scale_needed: f64,
    /// The map's [`PerturbationScale`].
    pub scale_claimed: f64,
    /// Whether `origin(t)` was the same at every time checked.
    pub origin_constant: bool,
    /// The largest relative error of the finite-difference Jacobian.
    pub max_jacobian_error: f64,
}

fn violation<T: Real, const N: usize>(
    rule: MapRule,
    t: T,
    zeta: &SVector<T, N>,
    component: usize,
    expected: f64,
    got: f64,
) -> MapContractViolation {
    MapContractViolation {
        rule,
        t: to_f64(t),
        zeta: zeta.iter().map(|v| to_f64(*v)).collect(),
        component,
        expected,
        got,
    }
}

/// The outcome of one point: whether it was saturated, `max 1/(J g)`, the Jacobian error.
struct PointCheck {
    saturated: bool,
    scale_needed: f64,
    jacobian_error: f64,
}

/// Checks every rule of the contract at one point `(zeta, t)`; `Ok(true)` when the point was
/// checked in full, `Ok(false)` when `x` rounds onto a wall (only the rules that do not need
/// the inverse were checked). For a proptest of one's own: `check_point(&map, &zeta, t, &cfg)`
/// over a strategy of points.
pub fn check_point<T: Real, const N: usize, M>(
    map: &M,
    zeta: &SVector<T, N>,
    t: T,
    cfg: &ConformanceConfig,
) -> Result<bool, MapContractViolation>
where
    M: ConstraintMap<T, N> + PerturbationScale,
{
    point(map, zeta, t, cfg).map(|p| !p.saturated)
}

fn point<T: Real, const N: usize, M>(
    map: &M,
    zeta: &SVector<T, N>,
    t: T,
    cfg: &ConformanceConfig,
) -> Result<PointCheck, MapContractViolation>
where
    M: ConstraintMap<T, N> + PerturbationScale,
{
    let v = |rule, k, expected, got| violation(rule, t, zeta, k, expected, got);
    let x = map.to_constrained(zeta, t);
    let xf = x.map(to_f64);
    for k in 0..N {
        if !xf[k].is_finite() {
            return Err(v(MapRule::FiniteImage, k, 0.0, xf[k]));
        }
    }
    let bounds = map.bounds(t);
    let eps = to_f64(T::default_epsilon());
    let ulp = |w: f64| eps * w.abs().max(f64::MIN_POSITIVE);
    // An image on a wall, or beyond it by no more than a few ulps (of the larger of the two
    // walls: the rounding of the map's own arithmetic), is an interior point rounded onto it:
    // the round trip cannot hold there, it is skipped. One beyond a wall by more is outside
    // the set.
    let mut saturated = false;
    if let Some((lo, hi)) = bounds {
        for k in 0..N {
            let (l, h) = (to_f64(lo[k]), to_f64(hi[k]));
            let r = 4.0 * ulp(l.abs().max(h.abs()));
            if xf[k] < l - r {
                return Err(v(MapRule::ImageInside, k, l, xf[k]));
            }
            if xf[k] > h + r {
                return Err(v(MapRule::ImageInside, k, h, xf[k]));
            }
            saturated |= x[k] <= lo[k] || x[k] >= hi[k];
        }
    }
    if !saturated {
        if !map.contains(&x, t) {
            return Err(v(MapRule::ImageInside, 0, 1.0, 0.0));
        }
        let back = map
            .to_unconstrained(&x, t)
            .map_err(|_| v(MapRule::RoundTrip, 0, to_f64(zeta[0]), f64::NAN))?;
        for k in 0..N {
            let (z, b) = (to_f64(zeta[k]), to_f64(back[k]));
            // The rounding of x_k, carried back through 1/J: a few ulps of x over J.
            let j = to_f64(map.jacobian(zeta, t)[k]).abs();
            let tol = cfg.rtol * (1.0 + z.abs()) + 4.0 * ulp(xf[k]) / j;
            if !((b - z).abs() <= tol) {
                return Err(v(MapRule::RoundTrip, k, z, b));
            }
        }
    }
    if let Some((lo, hi)) = bounds {
        // On a wall and beyond it (by a quarter of the width): "on or outside" is refused.
        for k in 0..N {
            let width = hi[k] - lo[k];
            let quarter = width / c::<T>(4.0);
            for wall in [lo[k], lo[k] - quarter, hi[k], hi[k] + quarter] {
                let mut w = x;
                w[k] = wall;
                if map.to_unconstrained(&w, t).is_ok() {
                    return Err(v(MapRule::WallRefused, k, to_f64(wall), 0.0));
                }
            }
        }
    }
    let jac = map.jacobian(zeta, t);
    let gain = map.uncertainty_gain(zeta, t);
    let mut jacobian_error: f64 = 0.0;
    let mut scale_needed: f64 = 0.0;
    for k in 0..N {
        let jk = to_f64(jac[k]);
        if !(jk > 0.0 && jk.is_finite()) {
            return Err(v(MapRule::Monotone, k, 0.0, jk));
        }
        // Central difference in zeta_k, step eps^(1/3) (1 + |zeta_k|).
        let h = eps.cbrt() * (1.0 + to_f64(zeta[k]).abs());
        let (mut zp, mut zm) = (*zeta, *zeta);
        zp[k] += c::<T>(h);
        zm[k] -= c::<T>(h);
        let step = to_f64(zp[k]) - to_f64(zm[k]);
        let d = (map.to_constrained(&zp, t) - map.to_constrained(&zm, t)).map(to_f64) / step;
        // Allowed: fd_rtol relative to J_k, plus the rounding of x carried over the step.
        let rounding = 4.0 * eps * xf.amax().max(1.0) / step;
        let err = (d[k] - jk).abs();
        jacobian_error = jacobian_error.max(err / (jk + rounding));
        if !(err <= cfg.fd_rtol * jk + rounding) {
            return Err(v(MapRule::JacobianDiagonal, k, d[k], jk));
        }
        for j in (0..N).filter(|&j| j != k) {
            if !(d[j].abs() <= cfg.fd_rtol * jk + rounding) {
                return Err(v(MapRule::Componentwise, j, 0.0, d[j]));
            }
        }
        let gk = to_f64(gain[k]);
        if !(gk > 0.0 && gk.is_finite()) {
            return Err(v(MapRule::UncertaintyGainPositive, k, 0.0, gk));
        }
        scale_needed = scale_needed.max(1.0 / (jk * gk));
    }
    let claimed = map.perturbation_scale();
    if !(scale_needed <= claimed * (1.0 + cfg.rtol)) {
        let k = (0..N)
            .max_by(|&a, &b| {
                let f = |i: usize| 1.0 / (to_f64(jac[i]) * to_f64(gain[i]));
                f(a).total_cmp(&f(b))
            })
            .unwrap_or(0);
        return Err(v(MapRule::Scale, k, claimed, scale_needed));
    }
    // Time derivative at fixed zeta: central difference in t.
    let tf = to_f64(t);
    let ht = eps.cbrt() * (1.0 + tf.abs());
    let (tp, tm) = (c::<T>(tf + ht), c::<T>(tf - ht));
    let dt = to_f64(tp) - to_f64(tm);
    let dxdt = (map.to_constrained(zeta, tp) - map.to_constrained(zeta, tm)).map(to_f64) / dt;
    let td = map.time_derivative(zeta, t).map(to_f64);
    for k in 0..N {
        let rounding = 4.0 * eps * xf.amax().max(1.0) / dt;
        // Relative to the derivative itself (a static map: the rounding alone).
        if !((dxdt[k] - td[k]).abs() <= cfg.fd_rtol * dxdt[k].abs() + rounding) {
            return Err(v(MapRule::TimeDerivative, k, dxdt[k], td[k]));
        }
    }
    Ok(PointCheck {
        saturated,
        scale_needed,
        jacobian_error,
    })
}

/// Runs the contract's rules over the grid of `cfg` (and the origin at every time): `Ok` with
/// what was seen, or the first broken rule ([`ConformanceError::Contract`]); settings that
/// check nothing (no times or no values) are refused first ([`ConformanceError::Config`]).
pub fn check_map<T: Real, const N: usize, M>(
    map: &M,
    cfg: &ConformanceConfig,
) -> Result<MapConformance, ConformanceError>
where
    M: ConstraintMap<T, N> + PerturbationScale,
{
    cfg.validate()?;
    let vals = &cfg.zeta_values;
    let mut out = MapConformance {
        points: 0,
        saturated: 0,
        scale_needed: 0.0,
        scale_claimed: map.perturbation_scale(),
        origin_constant: true,
        max_jacobian_error: 0.0,
    };
    let mut origin0: Option<SVector<f64, N>> = None;
    for &tf in &cfg.times {
        let t = c::<T>(tf);
        let z0 = map.origin(t);
        let x0 = map.to_constrained(&z0, t).map(to_f64);
        for k in 0..N {
            let tol = cfg.rtol * (1.0 + to_f64(z0[k]).abs()) * to_f64(map.jacobian(&z0, t)[k]);
            if !(x0[k].abs() <= tol.max(4.0 * to_f64(T::default_epsilon()))) {
                return Err(violation(MapRule::Origin, t, &z0, k, 0.0, x0[k]).into());
            }
        }
        let z0f = z0.map(to_f64);
        match origin0 {
            None => origin0 = Some(z0f),
            Some(o) => out.origin_constant &= o == z0f,
        }
        let mut zetas = vec![z0];
        zetas.extend((0..vals.len()).map(|i| {
            SVector::<T, N>::from_fn(|k, _| c::<T>(vals[(i + 3 * k) % vals.len()]) + z0[k])
        }));
        for zeta in &zetas {
            let p = point(map, zeta, t, cfg)?;
            out.points += 1;
            out.saturated += usize::from(p.saturated);
            out.scale_needed = out.scale_needed.max(p.scale_needed);
            out.max_jacobian_error = out.max_jacobian_error.max(p.jacobian_error);
        }
    }
    Ok(out)
}
