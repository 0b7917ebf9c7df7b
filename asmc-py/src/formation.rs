//! The `formation` and `table1` programs' work as functions. The options are the programs'
//! own: the Python wrapper passes them as a command line, parsed by the same clap structs
//! ([`FormationArgs`], [`Table1Args`]), so a call and the program give the same run, bit for
//! bit, and refuse the same options with the same messages.

use crate::value_error;
use asmc_examples::cli::{FormationArgs, Table1Args};
use asmc_examples::designs::run_design;
use asmc_examples::output::formation_json;
use asmc_examples::program::{table_scenarios, FormationRun};
use asmc_examples::scenario::GainsFile;
use asmc_examples::table::run_table_files;
use asmc_examples::{Design, TraceRow};
use asmc_plants::formation::ActuatorMode;
use clap::Parser;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The trace as columns: name -> flat list (row-major for the vector columns).
fn trace_columns<'py>(py: Python<'py>, trace: &[TraceRow]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let col =
        |f: &dyn Fn(&TraceRow) -> Vec<f64>| -> Vec<f64> { trace.iter().flat_map(f).collect() };
    d.set_item("t", col(&|r| vec![r.t]))?;
    d.set_item("leader", col(&|r| r.leader.to_vec()))?;
    d.set_item("follower", col(&|r| r.follower.to_vec()))?;
    d.set_item("x", col(&|r| r.x.to_vec()))?;
    d.set_item("measured", col(&|r| r.measured.to_vec()))?;
    d.set_item("r_err", col(&|r| r.r_err.to_vec()))?;
    d.set_item("u", col(&|r| r.u.to_vec()))?;
    d.set_item("sigma", col(&|r| r.sigma.to_vec()))?;
    d.set_item("e", col(&|r| r.e.to_vec()))?;
    d.set_item("gain", col(&|r| vec![r.gain]))?;
    let restarted: Vec<bool> = trace.iter().map(|r| r.restarted).collect();
    d.set_item("restarted", restarted)?;
    Ok(d)
}

/// One run as `formation ARGV... --format json`: `(report JSON, trace columns)`.
#[pyfunction]
pub fn formation_run<'py>(
    py: Python<'py>,
    argv: Vec<String>,
) -> PyResult<(String, Bound<'py, PyDict>)> {
    let args = FormationArgs::try_parse_from(std::iter::once("formation".to_string()).chain(argv))
        .map_err(|e| value_error(e.render().to_string().trim_end()))?;
    let o = FormationRun::from_args(&args).map_err(value_error)?;
    let r = py
        .detach(|| run_design::<f64>(&o.design, &o.gains, &o.spec))
        .map_err(value_error)?;
    let json = formation_json(&r, &o.scenario.name, &o.spec).to_string();
    Ok((json, trace_columns(py, &r.trace)?))
}

fn table_args(argv: Vec<String>) -> PyResult<Table1Args> {
    Table1Args::try_parse_from(std::iter::once("table1".to_string()).chain(argv))
        .map_err(|e| value_error(e.render().to_string().trim_end()))
}

/// Table 1 as `table1 ARGV... --format json` prints it, on `jobs` threads, for the given
/// seeds (`None`: `1..=--seeds`): the rows' JSON.
#[pyfunction]
#[pyo3(signature = (argv, seeds=None, jobs=1))]
pub fn table1_rows(
    py: Python<'_>,
    argv: Vec<String>,
    seeds: Option<Vec<u64>>,
    jobs: usize,
) -> PyResult<String> {
    let a = table_args(argv)?;
    let scenarios = table_scenarios(&a).map_err(value_error)?;
    let gains = match &a.gains_file {
        Some(path) => GainsFile::load(path)
            .map_err(|e| value_error(format!("--gains-file {}: {e}", path.display())))?,
        None => GainsFile::default(),
    };
    let seeds = seeds.unwrap_or_else(|| (1..=a.seeds).collect());
    if seeds.is_empty() {
        return Err(value_error("invalid seeds = []: at least one seed"));
    }
    let actuator = a.actuator.map(ActuatorMode::from);
    let designs = Design::all();
    let rows = py
        .detach(|| run_table_files(&designs, &scenarios, &seeds, actuator, &gains, jobs.max(1)))
        .map_err(value_error)?;
    serde_json::to_string(&rows).map_err(value_error)
}
