//! The falsifier measured as the falsification literature measures one (ARCH-COMP's
//! falsification category, FalStar, Breach): on planted failures with a known cause
//! ([`planted`]), the success rate and the mean and median number of simulations to the first
//! violation over many seeds at a fixed budget, for the repository's falsifier ([`minimize`]:
//! Nelder-Mead from the base case, then (1+1)-ES restarts from uniform random points, the
//! restart rule fitted to the budget), the same after a uniform initial design, and
//! uniform random search ([`random_search`]) over the same cube with the same budget.
//!
//! ```text
//! cargo run --release -p asmc-verify --example falsify_bench -- \
//!     [--seeds 50] [--budget 300] [--sample 2000] [--design 50] [--threads N] [--json PATH]
//! ```
//!
//! The Markdown table goes to stdout, the JSON to `--json` (if given), progress to stderr.
//! Every run is deterministic in its seed; runs are spread over `--threads` std threads and
//! gathered in a fixed order, so the output is identical for any thread count.
mod planted;

use asmc_verify::falsify::{minimize, random_search, FirstViolation, SearchConfig, SplitMix64};
use planted::{Family, DIM, FAMILIES};
use serde::Serialize;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// A search method of the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Method {
    /// Nelder-Mead from the base case, then evolution-strategy restarts.
    NelderMead,
    /// A uniform initial design, then the falsifier from its best point.
    DesignNelderMead,
    /// Uniform random search.
    Random,
}

const METHODS: [Method; 3] = [Method::NelderMead, Method::DesignNelderMead, Method::Random];

impl Method {
    fn name(self, design: usize) -> String {
        match self {
            Method::NelderMead => "Nelder-Mead, then (1+1)-ES restarts (the falsifier)".into(),
            Method::DesignNelderMead => format!("{design} uniform points, then the falsifier"),
            Method::Random => "uniform random".into(),
        }
    }
    fn id(self) -> &'static str {
        match self {
            Method::NelderMead => "nelder_mead",
            Method::DesignNelderMead => "design_nelder_mead",
            Method::Random => "random",
        }
    }
}

/// One seed's run of one method on one family: the first violation, counted by
/// [`FirstViolation`], and whether its point replays.
fn run_one(
    family: Family,
    method: Method,
    seed: u64,
    budget: usize,
    design: usize,
) -> FirstViolation {
    let mut seen = FirstViolation::new();
    let cfg = SearchConfig::new(budget, seed).until_below(0.0);
    let f = |z: &[f64]| family.evaluate(z).objective;
    match method {
        Method::NelderMead => {
            minimize(&family.base_point(), |z| seen.observe(z, f(z)), &cfg);
        }
        Method::DesignNelderMead => {
            let cfg = cfg.with_initial_design(design);
            minimize(&family.base_point(), |z| seen.observe(z, f(z)), &cfg);
        }
        Method::Random => {
            random_search(DIM, |z| seen.observe(z, f(z)), &cfg);
        }
    }
    seen
}

/// Runs `jobs` closures on `threads` std threads and returns their results in job order.
fn parallel<R: Send>(n: usize, threads: usize, job: impl Fn(usize) -> R + Sync) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let out: Mutex<Vec<Option<R>>> = Mutex::new((0..n).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..threads.max(1) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= n {
                    break;
                }
                let r = job(i);
                out.lock().unwrap()[i] = Some(r);
            });
        }
    });
    out.into_inner()
        .unwrap()
        .into_iter()
        .map(Option::unwrap)
        .collect()
}

#[derive(Debug, Serialize)]
struct MethodRow {
    method: &'static str,
    name: String,
    seeds: usize,
    successes: usize,
    success_rate: f64,
    mean_to_first: Option<f64>,
    median_to_first: Option<f64>,
    first_indices: Vec<Option<usize>>,
    counterexamples_replayed: usize,
    /// The lowest seed's counterexample, as a replayable case.
    first_counterexample: Option<serde_json::Value>,
}

#[derive(Debug, Serialize)]
struct FamilyRow {
    family: &'static str,
    name: &'static str,
    cause: &'static str,
    base_objective: f64,
    base_violated: bool,
    base_stop: String,
    uniform_sample: usize,
    uniform_violations: usize,
    uniform_violation_rate: f64,
    methods: Vec<MethodRow>,
}

#[derive(Debug, Serialize)]
struct Bench {
    seeds: usize,
    budget: usize,
    design: usize,
    dimension: usize,
    families: Vec<FamilyRow>,
}

fn median(v: &mut [usize]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_unstable();
    let m = v.len() / 2;
    Some(if v.len() % 2 == 1 {
        v[m] as f64
    } else {
        (v[m - 1] + v[m]) as f64 / 2.0
    })
}

/// The benchmark's options (`--help` prints them; a bad value is refused with exit status 2).
#[derive(Debug, clap::Parser)]
#[command(
    name = "falsify_bench",
    about = "The falsifier against uniform random search on planted failures"
)]
struct Options {
    /// Seeds per method and planted failure.
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u32).range(1..))]
    seeds: u32,
    /// Simulations per search.
    #[arg(long, default_value_t = 300, value_parser = clap::value_parser!(u32).range(1..))]
    budget: u32,
    /// Uniform points that estimate each failure's violation rate.
    #[arg(long, default_value_t = 2000, value_parser = clap::value_parser!(u32).range(1..))]
    sample: u32,
    /// Uniform points before Nelder-Mead in the "initial design" method.
    #[arg(long, default_value_t = 50)]
    design: u32,
    /// Worker threads (the output does not depend on it) [default: available cores].
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=1024))]
    threads: Option<u16>,
    /// Write the results as JSON to this file.
    #[arg(long, value_name = "PATH")]
    json: Option<String>,
}

fn main() {
    let o = <Options as clap::Parser>::parse();
    let (seeds, budget, sample, design) = (
        o.seeds as usize,
        o.budget as usize,
        o.sample as usize,
        o.design as usize,
    );
    let threads = o.threads.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        usize::from,
    );
    let json_path = o.json;
    let mut families = Vec::new();
    for family in FAMILIES {
        let t = std::time::Instant::now();
        let base = family.evaluate(&family.base_point());
        // The difficulty: uniform points, each from its own stream (order-independent).
        let hits = parallel(sample, threads, |i| {
            let mut rng = SplitMix64::new(0xA5A5_0000_0000_0000 ^ i as u64);
            let z: Vec<f64> = (0..DIM).map(|_| rng.next_f64()).collect();
            family.evaluate(&z).violated
        });
        let uniform_violations = hits.iter().filter(|v| **v).count();
        eprintln!(
            "{}: base {:.3e}, uniform {uniform_violations}/{sample} ({:.0} s)",
            family.name(),
            base.objective,
            t.elapsed().as_secs_f64()
        );
        let mut methods = Vec::new();
        for method in METHODS {
            let t = std::time::Instant::now();
            let runs = parallel(seeds, threads, |s| {
                run_one(family, method, s as u64, budget, design)
            });
            let mut firsts: Vec<usize> = runs.iter().filter_map(|r| r.index).collect();
            for i in &firsts {
                assert!(*i <= budget, "a first violation beyond the budget: {i}");
            }
            let replayed = runs
                .iter()
                .filter_map(|r| r.z.as_ref())
                .filter(|z| family.evaluate(z).violated)
                .count();
            assert_eq!(replayed, firsts.len(), "a counterexample did not replay");
            let mean = (!firsts.is_empty())
                .then(|| firsts.iter().sum::<usize>() as f64 / firsts.len() as f64);
            let successes = firsts.len();
            let median_to_first = median(&mut firsts);
            eprintln!(
                "  {}: {successes}/{seeds} ({:.0} s)",
                method.name(design),
                t.elapsed().as_secs_f64()
            );
            methods.push(MethodRow {
                method: method.id(),
                name: method.name(design),
                seeds,
                successes,
                success_rate: successes as f64 / seeds.max(1) as f64,
                mean_to_first: mean,
                median_to_first,
                first_indices: runs.iter().map(|r| r.index).collect(),
                counterexamples_replayed: replayed,
                first_counterexample: runs
                    .iter()
                    .find_map(|r| r.z.as_ref())
                    .map(|z| serde_json::from_str(&family.case_json(z)).unwrap()),
            });
        }
        families.push(FamilyRow {
            family: family.id(),
            name: family.name(),
            cause: family.cause(),
            base_objective: base.objective,
            base_violated: base.violated,
            base_stop: base.stop,
            uniform_sample: sample,
            uniform_violations,
            uniform_violation_rate: uniform_violations as f64 / sample.max(1) as f64,
            methods,
        });
    }
    let bench = Bench {
        seeds,
        budget,
        design,
        dimension: DIM,
        families,
    };
    print_markdown(&bench);
    if let Some(path) = json_path {
        let text = serde_json::to_string_pretty(&bench).unwrap();
        std::fs::write(&path, text + "\n").unwrap_or_else(|e| panic!("{path}: {e}"));
    }
}

fn print_markdown(b: &Bench) {
    let fmt = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{v:.1}"));
    println!(
        "{} seeds, budget {} simulations, search cube of dimension {} (perturbation and x(0)).\n",
        b.seeds, b.budget, b.dimension
    );
    println!("| planted failure | uniform violation rate | base case | method | success | mean sims to first | median |");
    println!("|---|---|---|---|---|---|---|");
    for f in &b.families {
        for (k, m) in f.methods.iter().enumerate() {
            let (name, rate, base) = if k == 0 {
                (
                    // `|` inside a cell (`||e||`) would end it.
                    format!("{}: {}", f.name, f.cause).replace('|', "\\|"),
                    format!(
                        "{:.2} % ({}/{})",
                        100.0 * f.uniform_violation_rate,
                        f.uniform_violations,
                        f.uniform_sample
                    ),
                    if f.base_violated {
                        "violates".to_string()
                    } else {
                        format!("holds ({:.3})", f.base_objective)
                    },
                )
            } else {
                (String::new(), String::new(), String::new())
            };
            println!(
                "| {name} | {rate} | {base} | {} | {}/{} | {} | {} |",
                m.name,
                m.successes,
                m.seeds,
                fmt(m.mean_to_first),
                fmt(m.median_to_first)
            );
        }
    }
}
