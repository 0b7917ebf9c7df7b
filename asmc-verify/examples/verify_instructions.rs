//! Instructions per verified case, for `valgrind --tool=callgrind` (a figure that does not move
//! with the machine's load): runs `CASES` of the `verify` bench's 16 cases (cycling; law (9),
//! 20 s, every Theorem 1 claim, invariance and the horizon) with Dopri5 at `RTOL`
//! (`atol = RTOL/100`, `max_step = 0.1`) and claims every `RECORD_DT`, and prints the accepted
//! steps. `scripts/callgrind-verify.sh` subtracts the count with `CASES = 0` (start-up and
//! the draw).
//!
//! `cargo run --release -p asmc-verify --example verify_instructions -- RTOL RECORD_DT CASES [MODE]`
//!
//! `MODE`: `dense` (Dopri5 with dense output, `CheckConfig::dense_output`) or `segments` (steps
//! ended at every record instant); default: `CheckConfig::new`'s.
use asmc_core::sim::Integrator;
use asmc_verify::check::CheckConfig;
use asmc_verify::{case::*, strategy::*};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: verify_instructions RTOL RECORD_DT CASES [dense|segments]";
    if matches!(args.as_slice(), [h] if h == "--help" || h == "-h") {
        println!(
            "{usage}\n\nRuns CASES of the verify bench's 16 cases (cycling) with Dopri5 at RTOL \
             (atol = RTOL/100, max_step = 0.1),\nclaims every RECORD_DT, and prints the accepted \
             steps; for valgrind --tool=callgrind (scripts/callgrind-verify.sh).\n\
             dense: record instants interpolated (dense output); segments: steps end at every \
             record instant;\ndefault: CheckConfig::new's."
        );
        return;
    }
    let (rtol, record_dt, n, mode) = match args.as_slice() {
        [r, d, n] => (r, d, n, None),
        [r, d, n, m] if m == "dense" || m == "segments" => (r, d, n, Some(m == "dense")),
        _ => {
            eprintln!("{usage}");
            std::process::exit(2);
        }
    };
    let (Ok(rtol), Ok(record_dt), Ok(n)) = (
        rtol.parse::<f64>(),
        record_dt.parse::<f64>(),
        n.parse::<usize>(),
    ) else {
        eprintln!("{usage}");
        std::process::exit(2);
    };
    // The bench's draw (benches/verify.rs).
    let strat = cases::<2, _>(
        &CaseSpace::standard(),
        leakage_gains::<2>(&LeakageGainSpace::informative()),
    );
    let mut runner = TestRunner::deterministic();
    let cases: Vec<_> = (0..16)
        .map(|_| strat.new_tree(&mut runner).unwrap().current())
        .collect();
    let mut cfg = CheckConfig::<f64, 2>::new(20.0, record_dt).with_integrator(Integrator::Dopri5 {
        rtol,
        atol: rtol / 100.0,
        max_step: 0.1,
    });
    if let Some(dense) = mode {
        cfg = cfg.with_dense_output(dense);
    }
    let (mut steps, mut held) = (0usize, 0usize);
    for case in cases.iter().cycle().take(n) {
        let r = verify_law9(case, &cfg).expect("a valid case");
        steps += r.trajectory.steps;
        if std::env::var_os("VERIFY_DEBUG").is_some() {
            eprintln!(
                "{} {} {}",
                r.trajectory.stop_detail, r.trajectory.points, r.trajectory.t_reached
            );
        }
        held += r.trajectory.holds() as usize;
    }
    println!("{n} cases, {held} held, {steps} accepted steps");
}
