//! The gains of each design as the command line and the gains files name them: one table per
//! design of (name, where the value sits in the design's plain parameters), read for the
//! defaults and written by overrides before the law is built and checked.

use asmc_constraints::PerformanceFunction;
use asmc_core::laws::{AdaptivePiParams, PpcParams};
use asmc_core::real::{c, to_f64};
use asmc_core::{
    BarrierLawParams, BarrierPolicy, LeakageLawParams, ObeidParams, PForm, PtpbParams, Real,
};
use nalgebra::{Matrix2, Vector2};

/// One gain of a design as `--gain` names it, and where it sits in the design's plain
/// parameters (overrides are applied there, before the law is built and checked).
pub(crate) struct Knob<P> {
    pub name: &'static str,
    pub get: fn(&P) -> f64,
    pub set: fn(&mut P, f64),
}

/// The table's entries with their values in `p`, in the table's order.
pub(crate) fn listed<P>(p: &P, knobs: &[Knob<P>]) -> Vec<(String, f64)> {
    knobs
        .iter()
        .map(|knob| (knob.name.to_string(), (knob.get)(p)))
        .collect()
}

/// A knob for a scalar field: `knob!("eta", p => p.eta)`.
macro_rules! knob {
    ($name:expr, $p:ident => $place:expr) => {
        Knob {
            name: $name,
            get: |$p| to_f64($place),
            set: |$p, v| $place = c(v),
        }
    };
}

/// The parameters of a funnel design: the law's gains and the funnel's shape (the map's).
#[derive(Debug, Clone, Copy)]
pub(crate) struct FunnelDesign<L, T> {
    pub law: L,
    pub funnel: PerformanceFunction<T>,
}

pub(crate) fn leakage_params<T: Real>(mu: f64) -> LeakageLawParams<T, 2> {
    LeakageLawParams::<T, 2>::paper().with_mu(c(mu))
}

/// Laws (9) and (19): `Omega` and `Gamma` are scalars times the identity.
pub(crate) fn leakage_knobs<T: Real>() -> [Knob<LeakageLawParams<T, 2>>; 7] {
    [
        Knob {
            name: "Omega",
            get: |p| to_f64(p.omega[0]),
            set: |p, v| p.omega = Vector2::repeat(c(v)),
        },
        Knob {
            name: "Gamma",
            get: |p| to_f64(p.gamma[(0, 0)]),
            set: |p, v| p.gamma = Matrix2::identity() * c::<T>(v),
        },
        knob!("eta", p => p.eta),
        knob!("rho", p => p.rho),
        knob!("eps", p => p.eps),
        knob!("Kbar0", p => p.kbar0),
        knob!("mu", p => p.mu),
    ]
}

pub(crate) fn barrier_params<T: Real>(
    mu: f64,
    p_form: PForm,
    policy: BarrierPolicy,
) -> BarrierLawParams<T, 2> {
    let mut p = BarrierLawParams::<T, 2>::paper()
        .with_mu(c(mu))
        .with_policy(policy);
    p.p_form = p_form;
    p
}

pub(crate) fn barrier_knobs<T: Real>() -> [Knob<BarrierLawParams<T, 2>>; 6] {
    [
        Knob {
            name: "Omega",
            get: |p| to_f64(p.omega[0]),
            set: |p, v| p.omega = Vector2::repeat(c(v)),
        },
        knob!("mu", p => p.mu),
        knob!("iota", p => p.iota),
        knob!("Tc", p => p.tc),
        knob!("eps_t", p => p.eps_t),
        knob!("varrho", p => p.varrho),
    ]
}

pub(crate) fn obeid_knobs<T: Real>() -> [Knob<ObeidParams<T, 2>>; 7] {
    [
        knob!("gbar", p => p.gbar),
        knob!("gamma0_u", p => p.gamma0[0]),
        knob!("gamma0_v", p => p.gamma0[1]),
        knob!("eps_u", p => p.eps[0]),
        knob!("eps_v", p => p.eps[1]),
        knob!("F_u", p => p.f[0]),
        knob!("F_v", p => p.f[1]),
    ]
}

pub(crate) fn ptpb_knobs<T: Real>() -> [Knob<PtpbParams<T>>; 5] {
    [
        knob!("Tc", p => p.tc),
        knob!("eps", p => p.eps),
        knob!("alpha", p => p.alpha),
        knob!("kappa", p => p.iota),
        knob!("Theta", p => p.theta),
    ]
}

pub(crate) fn ppc_params<T: Real>() -> FunnelDesign<PpcParams<T, 2>, T> {
    FunnelDesign {
        law: PpcParams::paper(),
        funnel: PerformanceFunction::ppc_paper(),
    }
}

pub(crate) fn ppc_knobs<T: Real>() -> [Knob<FunnelDesign<PpcParams<T, 2>, T>>; 7] {
    [
        knob!("K1_u", p => p.law.k1[0]),
        knob!("K1_v", p => p.law.k1[1]),
        knob!("K2_u", p => p.law.k2[0]),
        knob!("K2_v", p => p.law.k2[1]),
        knob!("rho0", p => p.funnel.rho0),
        knob!("rho_inf", p => p.funnel.rho_inf),
        knob!("l", p => p.funnel.l),
    ]
}

pub(crate) fn adaptive_pi_params<T: Real>() -> FunnelDesign<AdaptivePiParams<T>, T> {
    FunnelDesign {
        law: AdaptivePiParams::paper(),
        funnel: PerformanceFunction::adaptive_pi_paper(),
    }
}

pub(crate) fn adaptive_pi_knobs<T: Real>() -> [Knob<FunnelDesign<AdaptivePiParams<T>, T>>; 9] {
    [
        knob!("Kp_bar", p => p.law.kp_bar),
        knob!("beta", p => p.law.beta),
        knob!("iota", p => p.law.iota),
        knob!("sigma", p => p.law.sigma),
        knob!("gamma", p => p.law.gamma),
        knob!("eta0", p => p.funnel.rho0),
        knob!("eta_inf", p => p.funnel.rho_inf),
        knob!("a0", p => p.funnel.l),
        knob!("Khat0", p => p.law.khat0),
    ]
}
