//! # asmc-verify
//!
//! Property-based verification of constrained sliding-mode controllers, as a library: a
//! researcher states a controller's claims (a [`Certificate`]) and gets them tested over random
//! plants, perturbations and initial conditions that satisfy the stated assumptions, with a
//! shrunk, replayable (serde) counterexample when a claim fails.
//!
//! - [`strategy`]: proptest strategies for boxes `delta1 < 0 < delta2`, interior initial states,
//!   perturbations satisfying Assumption 1 (`||alpha|| <= max(alpha0, 1) alpha_bar`, sums of
//!   sinusoids with an abrupt level step), input gains `beta in [beta_lo, beta_hi]`, regressors
//!   with bounded condition number, and gains in the laws' admissible ranges. They generate
//!   parameters; objects are built from them ([`plant`]), so shrinking keeps every assumption.
//! - [`certificate`]: the [`Certificate`] trait (Lyapunov candidate, its exact derivative along
//!   the closed-loop vector field, and claims), and the paper's: [`Theorem1`] for any leakage
//!   composition (laws (9)/(19), or any model, map meeting the map contract and surface;
//!   `V = sigma^T sigma/2 + (Kbar - q*)^2/(2 eta)`), [`Theorem2`] for any barrier composition
//!   (21) (`W = e^T e/2`); their claim identifiers as [`PaperClaim`], each with its
//!   [`ClaimForm`] (as printed, corrected by a reading, from the proof, a posteriori).
//! - [`check`]: [`check_trajectory`] runs `asmc_core::sim::run_continuous` on **any plant**,
//!   `f64` or `f32` (what it needs is `asmc_core::Plant::output_rate`; a plant without it is refused with
//!   [`CheckError::OutputRate`]) and evaluates every claim at every record instant, with
//!   `xdot` from the plant's vector field under the evaluated command (never by differencing
//!   samples), plus box invariance, existence on the horizon and (optionally) a control bound.
//!   Each claim's report has its worst margin, where and when, and, for bounds, the tightness
//!   (observed worst over guaranteed). The [`Verdict`] is held, failed, or **inconclusive** when
//!   the integrator forced a step that failed its tolerance and no counterexample stands
//!   without it ([`TrajectoryReport::strict`] fails on it).
//! - [`sampled`]: the loop as deployed: [`check_sampled`] runs the sampled-data loop
//!   (zero-order hold at `fs`, forward-Euler controller states) in the controller's scalar
//!   (`f32` or `f64`) on any plant, with the certificate's claims at the samples (pointwise
//!   ones at every sample, envelopes after the first, conditional ones where their condition
//!   holds) and, between samples, only the box, at the integrator's sub-step ends;
//!   [`sampled_band`] measures the quasi-sliding band, and `fit_power` its log-log slope.
//! - [`conformance`]: the `ConstraintMap` contract as a test a user runs on their own map
//!   ([`conformance::check_map`]).
//! - [`case`]: serializable cases and the paper's laws verified on them ([`verify_law9`],
//!   [`verify_law19`], [`verify_law21`]); a [`Report`] carries its case, which replays it.
//! - [`falsify`]: a deterministic budgeted search (optionally after a uniform initial design):
//!   Nelder-Mead from the start, then (1+1)-ES restarts from uniform random points, the restart
//!   rule fitted to the budget; it minimises a claim's margin over the perturbation and the
//!   initial state; uniform [`random_search`] over the same cube as its baseline, and
//!   [`FirstViolation`] to count the simulations to a search's first violation.
//! - [`guide`]: "verify your own controller", step by step (doctested).
//!
//! "Reading N" in these docs is section N of the repository's `docs/readings.md` (what the
//! paper prints, what is checked instead, and the test that checks it).
//!
//! What is checked of Theorem 1, and why not only as printed: the proof's step (16) uses
//! `sigma^T sat(sigma/eps) = ||sigma||`, true only outside the boundary layer (reading 4 of `docs/readings.md`).
//! [`Theorem1`] therefore states the printed inequality (17), the same restricted to
//! `||sigma|| >= eps`, the inequality with the layer term `Kbar h ||f|| (||sigma|| - ||sigma||^2/eps)`
//! (and its bound `Kbar h ||f|| eps/4`) everywhere, and envelopes/ultimate bounds with and
//! without that term. With the term, the envelope and ultimate bound are **trajectory-dependent
//! (a posteriori)**: their constant is the largest `Kbar h ||f||` seen inside the layer on the
//! run being checked (`h ||f||` is unbounded on the open box, so no constant follows from the
//! case's parameters alone); they are flagged so in every report ([`ClaimReport::a_posteriori`]).
//! The crate's tests show which of these the framework falsifies.
//!
//! Strict claims (`invariance`: `x` in the open box; `T2.barrier`: `||e|| < eps_t`) are checked
//! with zero tolerance: a point on the wall or on the barrier fails.
//!
//! Nothing passes unchecked: every [`ClaimReport`] carries a three-valued
//! [`ClaimOutcome`] (held on `evaluations` points, violated with its
//! counts, or not evaluated), and [`ClaimReport::holds`] (hence [`TrajectoryReport::holds`])
//! requires the claim to be evaluated as often as its spec's
//! [`Coverage`] demands: at least once for an unconditional claim (the
//! default), `min_evaluations` times for one declared [`ClaimSpec::conditional`]. A claim that
//! applies only under a condition the trajectory never meets is `NotEvaluated` and fails the
//! verdict unless declared `conditional(0)`. The paper's conditional claims are declared so:
//! Theorem 1's (17) outside the layer and its ultimate bounds (`conditional(0)`), Theorem 2's
//! (27) after `Tc` (`conditional(1)`) and (26) above the proof's threshold (`conditional(0)`:
//! the proof's bound keeps `||e||` below it, and the tests assert that it is not evaluated).
//! And no pass rests on an inexact trajectory: a run on which the integrator forced a step
//! that failed its tolerance is never held; it is [`Verdict::Inconclusive`] unless a
//! counterexample does not depend on the inexact part (a violation at or before the first
//! forced step, or of a pointwise claim such as the `Vdot` inequalities), which makes it
//! [`Verdict::Failed`]. The fixed-step RK4 has no error control and is never inconclusive.
//!
//! ## Verifying your own controller
//!
//! A certificate for the leakage law stating `d/dt (||sigma||^2/2) <= ||sigma|| (h ||f|| q* - lambda_min(Gamma) ||sigma||)`
//! (true everywhere for any leakage law) and, to show a conditional claim, the same restricted
//! to outside the boundary layer `||sigma|| >= eps` (declared `conditional(0)`: a run that never
//! leaves the layer does not evaluate it, and that is allowed; an unconditional claim that is
//! never evaluated fails [`TrajectoryReport::holds`]):
//!
//! ```
//! use asmc_verify::{certificate::*, check::*, plant::*, strategy::*, case::*};
//! use proptest::{prelude::*, test_runner::TestRunner};
//! struct SigmaEnergy<'a>(&'a asmc_core::LeakageLaw<f64, 2, KnownModel<2>, asmc_constraints::LogisticBox<f64, 2>>, f64);
//! const CLAIMS: [ClaimSpec; 2] = [
//!     ClaimSpec::new("energy", "sigma^T sigma_dot <= ||sigma|| (h||f|| q* - lambda ||sigma||)"),
//!     ClaimSpec::new("energy.outside_layer", "the same where ||sigma|| >= eps").conditional(0),
//! ];
//! impl Certificate<2> for SigmaEnergy<'_> {
//!     type State = asmc_core::ControllerState<nalgebra::Vector2<f64>, (), f64>;
//!     type Memory = ();
//!     fn claims(&self) -> &[ClaimSpec] { &CLAIMS }
//!     fn lyapunov(&self, p: &FlowPoint<'_, 2, Self::State>) -> f64 { 0.5 * p.eval.signals.sigma.norm_squared() }
//!     fn lyapunov_rate(&self, p: &FlowPoint<'_, 2, Self::State>) -> f64 {
//!         let g = &p.eval.signals;
//!         g.sigma.dot(&sigma_rate(self.0.map(), self.0.surface(), p.t, &g.zeta, &g.chi, &p.xdot))
//!     }
//!     fn start(&self, _: &FlowPoint<'_, 2, Self::State>) {}
//!     fn check(&self, p: &FlowPoint<'_, 2, Self::State>, _: &mut (), sink: &mut ClaimSink) {
//!         let (g, lam) = (&p.eval.signals, lambda_min(&self.0.params().gamma));
//!         let (vdot, rhs) = (self.lyapunov_rate(p), g.sigma.norm() * (g.h * g.f_norm * self.1 - lam * g.sigma.norm()));
//!         sink.check(0, vdot, rhs);
//!         if g.sigma.norm() >= self.0.switching().eps() {
//!             sink.check(1, vdot, rhs);
//!         }
//!     }
//! }
//! let mut space = CaseSpace::standard();
//! space.t_end = 5.0;
//! let mut runner = TestRunner::new(ProptestConfig::with_cases(4));
//! runner.run(&cases::<2, _>(&space, leakage_gains::<2>(&LeakageGainSpace::informative())), |case| {
//!     let law = law9(&case).unwrap();
//!     let cert = SigmaEnergy(&law, case.plant.assumptions().q_star(case.bx.perturbation_scale()));
//!     let plant = case.plant.plant();
//!     let r = check_trajectory(&plant, &law, &cert, plant.state(case.x0()), &CheckConfig::new(case.t_end, 0.05)).unwrap();
//!     prop_assert!(r.holds(), "{:?}", r.failed());
//!     // Held at every checked point; the conditional claim held where it applied, or never applied.
//!     prop_assert_eq!(r.claim("energy").unwrap().outcome, ClaimOutcome::Held { evaluations: r.points });
//!     let outside = r.claim("energy.outside_layer").unwrap();
//!     prop_assert!(!outside.outcome.is_violated() && outside.holds());
//!     Ok(())
//! }).unwrap();
//! ```
#![warn(missing_docs)]
// `!(a >= b)` is deliberate: a NaN margin must count as a failure.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod case;
pub mod certificate;
pub mod check;
mod claim_run;
pub mod conformance;
pub mod falsify;
#[doc = include_str!("../../docs/guide-verify.md")]
pub mod guide {}
mod memo;
pub mod plant;
pub mod sampled;
pub mod shard;
pub mod strategy;

pub use case::{verify_law19, verify_law21, verify_law9, Case, CaseSpace, Report};
pub use certificate::{
    Certificate, ClaimForm, ClaimIndexError, ClaimOutcome, ClaimReport, ClaimSink, ClaimSpec,
    Coverage, FlowPoint, PaperClaim, PerturbationScale, Theorem1, Theorem2,
};
pub use check::{check_trajectory, CheckConfig, CheckError, TrajectoryReport, Verdict};
pub use falsify::{
    minimize, perturbation_search, random_search, FirstViolation, SearchConfig, SearchResult,
};
pub use plant::{Assumptions, PlantParams, RandomPlant};
pub use sampled::{check_sampled, sampled_band, SampledCheckConfig};
