//! What `formation` writes: the JSON object and the text report of a run, and the trace as
//! CSV (one [`CsvRow`] per sample, written by the `csv` crate).

use crate::run::HoldIntegrator;
use crate::{RunResult, RunSpec, TraceRow};
use serde::{Serialize, Serializer};
use std::fmt::Write as _;
use std::path::Path;

/// A number in a CSV field, written with Rust's shortest round-trip `Display` (`1`, `0.25`,
/// `-0.0000001`, `NaN`), as the trace has always been written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CsvNumber(pub f64);

impl Serialize for CsvNumber {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(&self.0)
    }
}

/// One line of the trace CSV; the field names are the header.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CsvRow {
    /// Time (s).
    pub t: CsvNumber,
    /// Leader x (m).
    pub leader_x: CsvNumber,
    /// Leader y (m).
    pub leader_y: CsvNumber,
    /// Leader heading (rad).
    pub leader_theta: CsvNumber,
    /// Follower x (m).
    pub follower_x: CsvNumber,
    /// Follower y (m).
    pub follower_y: CsvNumber,
    /// Follower heading (rad).
    pub follower_theta: CsvNumber,
    /// True image error, u component.
    pub x_u: CsvNumber,
    /// True image error, v component.
    pub x_v: CsvNumber,
    /// Measured image error, u component.
    pub meas_u: CsvNumber,
    /// Measured image error, v component.
    pub meas_v: CsvNumber,
    /// Formation error, x (m).
    pub err_x: CsvNumber,
    /// Formation error, y (m).
    pub err_y: CsvNumber,
    /// Linear velocity command (m/s).
    pub b_cmd: CsvNumber,
    /// Angular velocity command (rad/s).
    pub w_cmd: CsvNumber,
    /// Sliding variable, u channel.
    pub sigma_u: CsvNumber,
    /// Sliding variable, v channel.
    pub sigma_v: CsvNumber,
    /// `e = sigma - kappa`, u channel.
    pub e_u: CsvNumber,
    /// `e = sigma - kappa`, v channel.
    pub e_v: CsvNumber,
    /// Gain magnitude.
    pub gain: CsvNumber,
}

impl From<&TraceRow> for CsvRow {
    fn from(s: &TraceRow) -> Self {
        let n = CsvNumber;
        Self {
            t: n(s.t),
            leader_x: n(s.leader[0]),
            leader_y: n(s.leader[1]),
            leader_theta: n(s.leader[2]),
            follower_x: n(s.follower[0]),
            follower_y: n(s.follower[1]),
            follower_theta: n(s.follower[2]),
            x_u: n(s.x[0]),
            x_v: n(s.x[1]),
            meas_u: n(s.measured[0]),
            meas_v: n(s.measured[1]),
            err_x: n(s.r_err[0]),
            err_y: n(s.r_err[1]),
            b_cmd: n(s.u[0]),
            w_cmd: n(s.u[1]),
            sigma_u: n(s.sigma[0]),
            sigma_v: n(s.sigma[1]),
            e_u: n(s.e[0]),
            e_v: n(s.e[1]),
            gain: n(s.gain),
        }
    }
}

/// Writes `trace` as CSV to `out`: a header line ([`CsvRow`]'s field names), then one
/// [`CsvRow`] per sample.
pub fn write_trace<W: std::io::Write>(mut out: W, trace: &[TraceRow]) -> csv::Result<()> {
    if trace.is_empty() {
        // csv writes the header with the first row: an empty trace gets the header alone.
        out.write_all(header_line()?.as_bytes())?;
        return Ok(());
    }
    let mut w = csv::Writer::from_writer(out);
    for s in trace {
        w.serialize(CsvRow::from(s))?;
    }
    w.flush()?;
    Ok(())
}

/// The header line of the CSV, with its line end.
fn header_line() -> csv::Result<String> {
    let nan = [f64::NAN; 2];
    let row = TraceRow {
        t: f64::NAN,
        leader: [f64::NAN; 3],
        follower: [f64::NAN; 3],
        x: nan,
        measured: nan,
        r_err: nan,
        u: nan,
        sigma: nan,
        e: nan,
        gain: f64::NAN,
        restarted: false,
        bounds: None,
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    w.serialize(CsvRow::from(&row))?;
    let text = String::from_utf8(w.into_inner().map_err(|e| e.into_error())?)
        .expect("csv writes the UTF-8 it is given");
    Ok(text.lines().next().unwrap_or_default().to_string() + "\n")
}

/// Writes `trace` as CSV into the file at `path` ([`write_trace`]), atomically
/// ([`crate::atomic::write_atomically`]): a failed write leaves no partial file.
pub fn write_trace_csv(path: &Path, trace: &[TraceRow]) -> csv::Result<()> {
    crate::atomic::write_atomically(path, |out| {
        write_trace(out, trace).map_err(std::io::Error::other)
    })
    .map_err(csv::Error::from)
}

/// The JSON report of a run (`formation --format json`). `integrator` names how the hold
/// intervals were integrated, `"rk4"` with its `steps_per_hold` or `"exact"` (the plant's
/// closed-form flow, `steps_per_hold` null), so that a report says which method made its
/// numbers.
pub fn formation_json(r: &RunResult, scenario: &str, spec: &RunSpec) -> serde_json::Value {
    let m = r.metrics;
    let (integrator, steps_per_hold) = match spec.integrator {
        HoldIntegrator::Rk4 => ("rk4", Some(spec.rk4_steps_per_hold())),
        HoldIntegrator::Exact => ("exact", None),
    };
    serde_json::json!({
        "design": r.design,
        "scenario": scenario,
        "actuator": spec.actuator.name(),
        "integrator": integrator,
        "steps_per_hold": steps_per_hold,
        "seed": spec.seed,
        "noise": spec.noise,
        "rmse_mm": m.map(|m| m.rmse_mm),
        "mape_pct": m.map(|m| m.mape_pct),
        "effort_b": m.map(|m| m.effort_b),
        "effort_w": m.map(|m| m.effort_w),
        "constraint_violated": r.constraint_violated,
        "feature_lost_at": r.feature_lost_at,
        "stop_reason": r.stop_reason,
        "stop_detail": r.stop_detail,
        "feasibility_ratios": crate::run::ratios_json::value(&r.feasibility_ratios),
    })
}

/// The text report of a run (`formation --format text`), one line per item.
pub fn formation_text(r: &RunResult, scenario: &str, spec: &RunSpec) -> String {
    let mut out = String::new();
    let noise = if spec.noise { "on" } else { "off" };
    let actuator = spec.actuator.name();
    let _ = writeln!(
        out,
        "{} | {scenario} leader | actuator {actuator} | noise {noise} (seed {})",
        r.design, spec.seed
    );
    let _ = writeln!(out, "stop: {}", r.stop_detail);
    let _ = match r.metrics {
        Some(m) => writeln!(
            out,
            "last {} s: RMSE {:.2} mm, MAPE {:.2} %, ||b_cmd|| {:.3}, ||w_cmd|| {:.3} ({} samples)",
            spec.window, m.rmse_mm, m.mape_pct, m.effort_b, m.effort_w, m.samples
        ),
        None => writeln!(
            out,
            "formation lost at t = {:.2} s: no steady-state metrics",
            r.feature_lost_at.unwrap_or(f64::NAN)
        ),
    };
    let ratios: Vec<String> = r
        .feasibility_ratios
        .iter()
        .map(|x| format!("{x:.3}"))
        .collect();
    let _ = writeln!(
        out,
        "feasibility |w_i x_d / b_i| per leader phase: {} (a steady state needs <= 1)",
        ratios.join(", ")
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_written_as_display_writes_them() {
        let row = TraceRow {
            t: 1.0,
            leader: [0.25, -1e-7, f64::NAN],
            follower: [1e21, 0.1 + 0.2, -0.0],
            x: [0.0; 2],
            measured: [0.0; 2],
            r_err: [0.0; 2],
            u: [0.0; 2],
            sigma: [0.0; 2],
            e: [0.0; 2],
            gain: 3.5,
            restarted: false,
            bounds: None,
        };
        let mut buf = Vec::new();
        write_trace(&mut buf, &[row]).unwrap();
        let text = String::from_utf8(buf).unwrap();
        let mut lines = text.lines();
        let header = "t,leader_x,leader_y,leader_theta,follower_x,follower_y,follower_theta,x_u,x_v,meas_u,meas_v,err_x,err_y,b_cmd,w_cmd,sigma_u,sigma_v,e_u,e_v,gain";
        assert_eq!(lines.next().unwrap(), header);
        let f = |x: f64| x.to_string();
        let expected = [1.0, 0.25, -1e-7, f64::NAN, 1e21, 0.1 + 0.2, -0.0]
            .map(f)
            .join(",");
        assert!(lines.next().unwrap().starts_with(&format!("{expected},0,")));
        let mut empty = Vec::new();
        write_trace(&mut empty, &[]).unwrap();
        assert_eq!(String::from_utf8(empty).unwrap(), format!("{header}\n"));
    }
}
