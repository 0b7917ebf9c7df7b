//! The workload of `scripts/callgrind.sh`, a stable figure for regressions: `instructions step
//! K` runs K control steps of law (9) (N = 2, f64, mu = 1, the formation-like regressor of
//! `asmc-core/benches/control_step.rs`), `instructions step075 K` the same at mu = 0.75, `instructions run K` runs K 120 s formation runs
//! (law (9), constant leader, `gain` actuator, noise on, seed 1; RK4 with 4 steps per hold, the
//! default), `instructions run1 K` the same with 1 step per hold (`--steps-per-hold 1`), `instructions run-exact K` on the plant's exact flow (`--integrator exact`), `instructions
//! run-exact-metrics K` the same keeping only the metrics window's samples, as `asmc run` does
//! without `--csv` or `--plots` (`Recording::Metrics`). The script counts the
//! instructions of K = 0 and K > 0 under callgrind and divides the difference by K, so that
//! process start-up does not count.

use asmc_constraints::LogisticBox;
use asmc_core::{leakage_law, FeedbackController, FnModel, LeakageLawParams};
use asmc_examples::designs::run_design_recording;
use asmc_examples::run::{HoldIntegrator, Recording};
use asmc_examples::{Design, GainOverrides, RunSpec};
use asmc_plants::formation::{ActuatorMode, Scenario};
use nalgebra::{Matrix2, Vector2};
use std::hint::black_box;

fn phi(x: &Vector2<f64>) -> Matrix2<f64> {
    let (u, v, z) = (x[0] - 0.016, x[1] + 0.17, 0.25);
    Matrix2::new(u * v / z, -u * u - 1.0, v * v / z, -u * v)
}

fn alpha0(x: &Vector2<f64>) -> f64 {
    let (u, v) = (x[0] - 0.016, x[1] + 0.17);
    v.abs() * (1.0 + u * u + v * v).sqrt()
}

fn steps(k: u64, mu: f64) -> f64 {
    let model = FnModel::new(phi, alpha0, 0.5).expect("beta_lo > 0");
    let bx = LogisticBox::new(Vector2::new(-0.38, -0.47), Vector2::new(0.40, 0.11))
        .expect("a valid box");
    let law =
        leakage_law(model, bx, &LeakageLawParams::paper().with_mu(mu)).expect("the paper's gains");
    let st = law
        .initial_state(0.0, &Vector2::new(0.18, 0.04))
        .expect("inside the box");
    let x = Vector2::new(0.05, -0.02);
    let mut acc = 0.0;
    for _ in 0..k {
        let (eval, _) = law
            .step(black_box(1.0), black_box(&x), black_box(&st), 1.0 / 30.0)
            .expect("a valid step");
        acc += eval.u[0];
    }
    acc
}

fn runs(
    k: u64,
    steps_per_hold: Option<u32>,
    integrator: HoldIntegrator,
    recording: Recording,
) -> f64 {
    let mut spec = RunSpec::paper(Scenario::Constant, ActuatorMode::Gain, 1);
    spec.steps_per_hold = steps_per_hold;
    spec.integrator = integrator;
    let gains = GainOverrides::default();
    let mut acc = 0.0;
    for _ in 0..k {
        let design = black_box(&Design::Law9 { mu: 1.0 });
        let r =
            run_design_recording::<f64>(design, &gains, &spec, recording).expect("the paper's run");
        acc += r.metrics.map_or(0.0, |m| m.rmse_mm);
    }
    acc
}

/// The workload to count.
#[derive(Clone, Copy, clap::ValueEnum)]
enum Work {
    /// K control steps of law (9) at mu = 1.
    Step,
    /// K control steps at mu = 0.75.
    Step075,
    /// K 120 s formation runs, 4 RK4 steps per hold.
    Run,
    /// K 120 s formation runs, 1 RK4 step per hold.
    Run1,
    /// K 120 s formation runs on the plant's exact flow (`--integrator exact`).
    RunExact,
    /// The same keeping only the metrics' samples (`asmc run` without `--csv`/`--plots`).
    RunExactMetrics,
}

/// The workload of scripts/callgrind.sh (see the file's documentation).
#[derive(clap::Parser)]
#[command(version)]
struct Args {
    /// What to run.
    #[arg(value_enum)]
    work: Work,
    /// How many times (0 measures the start-up alone).
    k: u64,
}

fn main() {
    let a = <Args as clap::Parser>::parse();
    let out = match a.work {
        Work::Step => steps(a.k, 1.0),
        Work::Step075 => steps(a.k, 0.75),
        Work::Run => runs(a.k, None, HoldIntegrator::Rk4, Recording::Trace),
        Work::Run1 => runs(a.k, Some(1), HoldIntegrator::Rk4, Recording::Trace),
        Work::RunExact => runs(a.k, None, HoldIntegrator::Exact, Recording::Trace),
        Work::RunExactMetrics => runs(a.k, None, HoldIntegrator::Exact, Recording::Metrics),
    };
    println!("{out}");
}
