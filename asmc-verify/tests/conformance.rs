//! The map contract's conformance test on the shipped maps and on a user's map: the logistic
//! box, the identity, the funnel, a user's tanh box (f64 and f32), and maps that break one rule
//! each, refused with that rule named.
// `!(a < b)` is deliberate: a NaN must be refused.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
use asmc_constraints::{FunnelMap, IdentityMap, LogisticBox};
use asmc_core::{ConstraintMap, ControlError, Real};
use asmc_verify::certificate::PerturbationScale;
use asmc_verify::conformance::{
    check_map, check_point, ConformanceConfig, ConformanceError, MapContractViolation, MapRule,
};
use nalgebra::{SVector, Vector2, Vector3};

/// A user's box `-r_k < x_k < r_k` by `x = r tanh(zeta)`: `J = r (1 - tanh^2)`,
/// `g = 1/(1 - tanh^2)`, so `J g = r` and the perturbation scale is `1/min r`.
#[derive(Debug, Clone, Copy)]
struct TanhBox<T: Real, const N: usize> {
    r: SVector<T, N>,
    /// What the map claims as its scale (the right one unless a test breaks it).
    claimed_scale: f64,
    /// A factor on the Jacobian (1 unless a test breaks it).
    jacobian_factor: T,
    /// The rule this instance breaks on purpose (`None`: a conforming map).
    broken: Option<MapRule>,
}

impl<T: Real, const N: usize> TanhBox<T, N> {
    fn new(r: SVector<T, N>) -> Self {
        let min = asmc_core::real::to_f64(r.min());
        Self {
            r,
            claimed_scale: 1.0 / min,
            jacobian_factor: T::one(),
            broken: None,
        }
    }
    fn breaking(rule: MapRule, r: SVector<T, N>) -> Self {
        Self {
            broken: Some(rule),
            ..Self::new(r)
        }
    }
}

impl<T: Real, const N: usize> ConstraintMap<T, N> for TanhBox<T, N> {
    fn to_unconstrained(&self, x: &SVector<T, N>, t: T) -> Result<SVector<T, N>, ControlError> {
        let mut z = SVector::zeros();
        for k in 0..N {
            let s = x[k] / self.r[k];
            // WallRefused: refuses the wall itself but accepts points beyond it.
            let outside = if self.broken == Some(MapRule::WallRefused) {
                s.abs() == T::one()
            } else {
                !(s.abs() < T::one())
            };
            if outside {
                return Err(ControlError::OutsideConstraint {
                    t: asmc_core::real::to_f64(t),
                    component: k,
                    value: asmc_core::real::to_f64(x[k]),
                    lower: -asmc_core::real::to_f64(self.r[k]),
                    upper: asmc_core::real::to_f64(self.r[k]),
                });
            }
            z[k] = s.atanh();
            if self.broken == Some(MapRule::RoundTrip) {
                z[k] *= asmc_core::real::c::<T>(1.01);
            }
        }
        Ok(z)
    }
    fn to_constrained(&self, zeta: &SVector<T, N>, _t: T) -> SVector<T, N> {
        // ImageInside: large zeta is sent beyond the box (|x| up to 1.64 r at |zeta| = 8).
        let spread = |z: T| match self.broken {
            Some(MapRule::ImageInside) => T::one() + z * z / asmc_core::real::c::<T>(100.0),
            _ => T::one(),
        };
        zeta.zip_map(&self.r, |z, r| r * z.tanh() * spread(z))
    }
    fn time_derivative(&self, zeta: &SVector<T, N>, _t: T) -> SVector<T, N> {
        // TimeDerivative: a static map claiming to move.
        match self.broken {
            Some(MapRule::TimeDerivative) => self.r / asmc_core::real::c::<T>(100.0),
            _ => SVector::zeros(),
        }
        .zip_map(zeta, |d, _| d)
    }
    fn jacobian(&self, zeta: &SVector<T, N>, _t: T) -> SVector<T, N> {
        zeta.zip_map(&self.r, |z, r| {
            let th = z.tanh();
            r * (T::one() - th * th) * self.jacobian_factor
        })
    }
    fn uncertainty_gain(&self, zeta: &SVector<T, N>, _t: T) -> SVector<T, N> {
        let sign = if self.broken == Some(MapRule::UncertaintyGainPositive) {
            -T::one()
        } else {
            T::one()
        };
        zeta.map(|z| {
            let th = z.tanh();
            sign / (T::one() - th * th)
        })
    }
    fn origin(&self, _t: T) -> SVector<T, N> {
        // Origin: a zeta0 that is not the image of x = 0.
        match self.broken {
            Some(MapRule::Origin) => SVector::repeat(asmc_core::real::c::<T>(0.1)),
            _ => SVector::zeros(),
        }
    }
    fn bounds(&self, _t: T) -> Option<(SVector<T, N>, SVector<T, N>)> {
        Some((-self.r, self.r))
    }
}

impl<T: Real, const N: usize> PerturbationScale for TanhBox<T, N> {
    fn perturbation_scale(&self) -> f64 {
        self.claimed_scale
    }
}

/// The broken rule of a map that must not pass.
fn broken<T: Real, const N: usize, M>(map: &M, cfg: &ConformanceConfig) -> MapContractViolation
where
    M: ConstraintMap<T, N> + PerturbationScale,
{
    match check_map(map, cfg) {
        Err(ConformanceError::Contract(v)) => v,
        other => panic!("expected a broken rule, got {other:?}"),
    }
}

#[test]
fn the_shipped_maps_conform() {
    let cfg = ConformanceConfig::for_scalar::<f64>();
    let bx = LogisticBox::new(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11)).unwrap();
    let r = check_map(&bx, &cfg).unwrap();
    println!("logistic box: {r:?}");
    assert!(r.origin_constant);
    // J g = lambda exactly: the needed scale is 1/min lambda, the claimed one.
    assert!(
        (r.scale_needed / r.scale_claimed - 1.0).abs() < 1e-12,
        "{r:?}"
    );
    let r = check_map::<f64, 3, _>(&IdentityMap, &cfg).unwrap();
    assert_eq!(
        (r.scale_needed, r.scale_claimed, r.saturated),
        (1.0, 1.0, 0)
    );
    let funnel = FunnelMap::from_box(
        Vector2::new(-0.38, -0.47),
        Vector2::new(0.40, 0.11),
        1.0,
        0.1,
        0.2,
    )
    .unwrap();
    let r = check_map(&funnel, &cfg).unwrap();
    println!("funnel: {r:?}");
    assert!(r.origin_constant);
    // a + b shrinks towards (c_lo + c_up) rho_inf: at t = 40 it is within 0.1 % of it.
    assert!(r.scale_needed <= r.scale_claimed && r.scale_needed > 0.99 * r.scale_claimed);
    // f32 maps too, at f32 tolerances.
    let bx32 = LogisticBox::new(Vector2::new(-0.38f32, -0.47), Vector2::new(0.40, 0.11)).unwrap();
    check_map(&bx32, &ConformanceConfig::for_scalar::<f32>()).unwrap();
}

#[test]
fn a_user_tanh_box_conforms_in_f64_and_f32() {
    let m = TanhBox::new(Vector3::new(0.5, 0.3, 1.2));
    let r = check_map(&m, &ConformanceConfig::for_scalar::<f64>()).unwrap();
    println!("tanh box: {r:?}");
    assert!((r.scale_needed * 0.3 - 1.0).abs() < 1e-9, "{r:?}");
    let m32 = TanhBox::new(Vector3::new(0.5f32, 0.3, 1.2));
    let r = check_map(&m32, &ConformanceConfig::for_scalar::<f32>()).unwrap();
    println!("tanh box f32: {r:?}");
    // One point, as a user's own proptest would call it.
    let ok = check_point(
        &m,
        &Vector3::new(0.2, -1.0, 2.0),
        0.0,
        &ConformanceConfig::for_scalar::<f64>(),
    );
    assert_eq!(ok, Ok(true));
}

#[test]
fn a_wrong_split_of_the_scale_is_refused() {
    let mut m = TanhBox::new(Vector2::new(0.5, 0.25));
    // Claiming 1/max r instead of 1/min r: q* would be too small by a factor of 2 in alpha*.
    m.claimed_scale = 2.0;
    let e = broken(&m, &ConformanceConfig::for_scalar::<f64>());
    assert_eq!(e.rule, MapRule::Scale);
    assert_eq!((e.component, e.expected), (1, 2.0));
    assert!((e.got - 4.0).abs() < 1e-9, "{e}");
    // A larger scale than needed is allowed (conservative) and reported.
    m.claimed_scale = 10.0;
    let r = check_map(&m, &ConformanceConfig::for_scalar::<f64>()).unwrap();
    assert!(r.scale_needed < r.scale_claimed);
}

#[test]
fn a_wrong_jacobian_is_refused() {
    let mut m = TanhBox::new(Vector2::new(0.5, 0.25));
    m.jacobian_factor = 1.01;
    let e = broken(&m, &ConformanceConfig::for_scalar::<f64>());
    assert_eq!(e.rule, MapRule::JacobianDiagonal, "{e}");
    m.jacobian_factor = -1.0;
    let e = broken(&m, &ConformanceConfig::for_scalar::<f64>());
    assert_eq!(e.rule, MapRule::Monotone, "{e}");
    // In f32 too: a Jacobian 1 % off is outside the f32 difference's tolerance.
    let mut m32 = TanhBox::new(Vector2::new(0.5f32, 0.25));
    m32.jacobian_factor = 1.01;
    let e = broken(&m32, &ConformanceConfig::for_scalar::<f32>());
    assert_eq!(e.rule, MapRule::JacobianDiagonal, "{e}");
}

/// A norm ball `||x|| < r` by a radial map is not componentwise: refused with that rule.
#[derive(Debug, Clone, Copy)]
struct RadialBall;

impl ConstraintMap<f64, 2> for RadialBall {
    fn to_unconstrained(&self, x: &Vector2<f64>, _t: f64) -> Result<Vector2<f64>, ControlError> {
        let n = x.norm();
        Ok(if n == 0.0 { *x } else { x * (n.atanh() / n) })
    }
    fn to_constrained(&self, zeta: &Vector2<f64>, _t: f64) -> Vector2<f64> {
        let n = zeta.norm();
        if n == 0.0 {
            *zeta
        } else {
            zeta * (n.tanh() / n)
        }
    }
    fn jacobian(&self, zeta: &Vector2<f64>, t: f64) -> Vector2<f64> {
        // The diagonal of the full Jacobian, by differences: all a componentwise map can say.
        let h = 1e-6;
        Vector2::from_fn(|k, _| {
            let mut zp = *zeta;
            zp[k] += h;
            let mut zm = *zeta;
            zm[k] -= h;
            (self.to_constrained(&zp, t)[k] - self.to_constrained(&zm, t)[k]) / (2.0 * h)
        })
    }
    fn uncertainty_gain(&self, zeta: &Vector2<f64>, t: f64) -> Vector2<f64> {
        self.jacobian(zeta, t).map(|j| 1.0 / j)
    }
    fn origin(&self, _t: f64) -> Vector2<f64> {
        Vector2::zeros()
    }
}

impl PerturbationScale for RadialBall {
    fn perturbation_scale(&self) -> f64 {
        1.0
    }
}

#[test]
fn a_radial_norm_ball_is_refused_as_not_componentwise() {
    let e = broken(&RadialBall, &ConformanceConfig::for_scalar::<f64>());
    assert_eq!(e.rule, MapRule::Componentwise, "{e}");
}

#[test]
fn a_map_breaking_one_rule_is_refused_with_that_rule_in_f64_and_f32() {
    let rules = [
        MapRule::ImageInside,
        MapRule::WallRefused,
        MapRule::RoundTrip,
        MapRule::TimeDerivative,
        MapRule::Origin,
        MapRule::UncertaintyGainPositive,
    ];
    for rule in rules {
        let m = TanhBox::breaking(rule, Vector3::new(0.5, 0.3, 1.2));
        let e = broken(&m, &ConformanceConfig::for_scalar::<f64>());
        assert_eq!(e.rule, rule, "{e}");
        let m32 = TanhBox::breaking(rule, Vector3::new(0.5f32, 0.3, 1.2));
        let e = broken(&m32, &ConformanceConfig::for_scalar::<f32>());
        assert_eq!(e.rule, rule, "f32: {e}");
    }
    // The image outside is found where the map sends a large zeta, beyond the wall it names.
    let m = TanhBox::breaking(MapRule::ImageInside, Vector3::new(0.5, 0.3, 1.2));
    let e = broken(&m, &ConformanceConfig::for_scalar::<f64>());
    assert!(
        e.zeta[e.component].abs() > 3.0 && e.got.abs() > e.expected.abs(),
        "{e}"
    );
    // A map accepting points beyond a wall (not on it) is refused at a point beyond it.
    let m = TanhBox::breaking(MapRule::WallRefused, Vector3::new(0.5, 0.3, 1.2));
    let e = broken(&m, &ConformanceConfig::for_scalar::<f64>());
    assert!(e.expected.abs() > [0.5, 0.3, 1.2][e.component], "{e}");
}

#[test]
fn settings_without_points_are_refused() {
    let m = TanhBox::new(Vector2::new(0.5, 0.25));
    let mut cfg = ConformanceConfig::for_scalar::<f64>();
    cfg.zeta_values.clear();
    match check_map(&m, &cfg) {
        Err(ConformanceError::Config(e)) => assert_eq!(e.name(), "zeta_values"),
        other => panic!("{other:?}"),
    }
    let mut cfg = ConformanceConfig::for_scalar::<f64>();
    cfg.times.clear();
    match check_map(&m, &cfg) {
        Err(ConformanceError::Config(e)) => assert_eq!(e.name(), "times"),
        other => panic!("{other:?}"),
    }
}
