//! A first-order plant `x' = alpha(x, t) + beta(x, t) Phi(x) u` (eq. (1)) from Python
//! callables, of dimension 1 to 6 chosen at run time, under law (9), (19) or (21) in the
//! sampled loop (zero-order hold at `fs`, RK4 with 4 steps per hold, as the formation runs).
//!
//! Each callback crosses into Python (a numpy array built for `x`, the result read back), so a
//! run costs about a microsecond per callback (README, "Using asmc from Python"); a plant in
//! Rust avoids it. A callback that raises ends the run (its exception is re-raised once the loop
//! has stopped); one that returns NaN or infinity makes the state non-finite, a typed stop.

use crate::value_error;
use asmc_constraints::{IdentityMap, LogisticBox};
use asmc_core::sim::{run_sampled, BoxMonitor, Integrator, Sample, SampledConfig};
use asmc_core::{
    barrier_law, leakage_law, BarrierLawParams, FeedbackController, FnModel, LeakageLawParams,
    PerfectSensor,
};
use asmc_plants::{PerturbedPlant, PerturbedState};
use nalgebra::{SMatrix, SVector};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::cell::{Cell, RefCell};

/// The user's callables and what calling them went through.
struct Callbacks<'py> {
    py: Python<'py>,
    alpha: Bound<'py, PyAny>,
    beta: Bound<'py, PyAny>,
    phi: Bound<'py, PyAny>,
    alpha0: Option<Bound<'py, PyAny>>,
    np_array: Bound<'py, PyAny>,
    /// The first error a callback raised or a result's wrong shape.
    error: RefCell<Option<PyErr>>,
    /// Callbacks made.
    calls: Cell<u64>,
}

impl<'py> Callbacks<'py> {
    fn fail(&self, e: PyErr) {
        let mut slot = self.error.borrow_mut();
        if slot.is_none() {
            *slot = Some(e);
        }
    }

    fn array<const N: usize>(&self, x: &SVector<f64, N>) -> PyResult<Bound<'py, PyAny>> {
        let list = PyList::new(self.py, x.iter().copied())?;
        self.np_array.call1((list,))
    }

    fn call<const N: usize>(
        &self,
        f: &Bound<'py, PyAny>,
        x: &SVector<f64, N>,
        t: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.calls.set(self.calls.get() + 1);
        let xa = self.array(x)?;
        match t {
            Some(t) => f.call1((xa, t)),
            None => f.call1((xa,)),
        }
    }

    /// Flat floats of a result that must hold `len` numbers: a number, a sequence or a
    /// nested (2-D) sequence, or a numpy array or scalar of those (read through `tolist()`).
    fn floats(&self, what: &str, r: &Bound<'py, PyAny>, len: usize) -> PyResult<Vec<f64>> {
        let plain = match r.getattr(pyo3::intern!(self.py, "tolist")) {
            Ok(tolist) => tolist.call0()?,
            Err(_) => r.clone(),
        };
        let flat = if let Ok(v) = plain.extract::<f64>() {
            vec![v]
        } else if let Ok(v) = plain.extract::<Vec<f64>>() {
            v
        } else if let Ok(rows) = plain.extract::<Vec<Vec<f64>>>() {
            let n = rows.first().map_or(0, Vec::len);
            if rows.iter().any(|row| row.len() != n) {
                return Err(value_error(format!("{what} returned ragged rows: {r}")));
            }
            rows.concat()
        } else {
            return Err(value_error(format!(
                "{what} returned {r}: expected {len} numbers (a number or an array)"
            )));
        };
        if flat.len() != len {
            return Err(value_error(format!(
                "{what} returned {} numbers: expected {len}",
                flat.len()
            )));
        }
        Ok(flat)
    }

    fn alpha<const N: usize>(&self, x: &SVector<f64, N>, t: f64) -> SVector<f64, N> {
        let r = self
            .call(&self.alpha, x, Some(t))
            .and_then(|r| self.floats("alpha(x, t)", &r, N));
        match r {
            Ok(v) => SVector::from_column_slice(&v),
            Err(e) => {
                self.fail(e);
                SVector::repeat(f64::NAN)
            }
        }
    }

    fn scalar<const N: usize>(
        &self,
        what: &str,
        f: &Bound<'py, PyAny>,
        x: &SVector<f64, N>,
        t: Option<f64>,
    ) -> f64 {
        match self.call(f, x, t).and_then(|r| self.floats(what, &r, 1)) {
            Ok(v) => v[0],
            Err(e) => {
                self.fail(e);
                f64::NAN
            }
        }
    }

    fn phi<const N: usize>(&self, x: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        match self
            .call(&self.phi, x, None)
            .and_then(|r| self.floats("Phi(x)", &r, N * N))
        {
            // The callable's array is row-major (numpy's default order).
            Ok(v) => SMatrix::from_row_slice(&v),
            Err(e) => {
                self.fail(e);
                SMatrix::repeat(f64::NAN)
            }
        }
    }
}

/// The recorded samples, flat, row-major.
#[derive(Default)]
struct Record {
    t: Vec<f64>,
    x: Vec<f64>,
    u: Vec<f64>,
    sigma: Vec<f64>,
    e: Vec<f64>,
    gain: Vec<f64>,
}

/// Runs `ctrl` on the user's plant and returns the result dict (trace as flat lists).
fn run<'py, const N: usize, C: FeedbackController<f64, N>>(
    cb: &Callbacks<'py>,
    plant: &PerturbedPlant<
        f64,
        N,
        impl Fn(&SVector<f64, N>, f64) -> SVector<f64, N>,
        impl Fn(&SVector<f64, N>, f64) -> f64,
        impl Fn(&SVector<f64, N>) -> SMatrix<f64, N, N>,
    >,
    ctrl: &C,
    x0: SVector<f64, N>,
    bounds: Option<(SVector<f64, N>, SVector<f64, N>)>,
    t_end: f64,
    fs: f64,
) -> PyResult<Bound<'py, PyDict>> {
    asmc_core::validate::positive("t_end", t_end).map_err(value_error)?;
    asmc_core::validate::positive("fs", fs).map_err(value_error)?;
    if t_end * fs > 1e7 {
        return Err(value_error(format!(
            "invalid t_end = {t_end}: <= 1e7 / fs (at most 1e7 samples a run)"
        )));
    }
    let mut cfg = SampledConfig::<f64, N>::new(t_end, fs).map_err(value_error)?;
    cfg.integrator = Integrator::Rk4 {
        max_step: 1.0 / (4.0 * fs),
    };
    if let Some((lo, hi)) = bounds {
        cfg.monitor = Some(BoxMonitor::new(lo, hi).map_err(value_error)?);
    }
    let mut rec = Record::default();
    let mut observe = |s: &Sample<'_, f64, N, PerturbedState<f64, N>, C::State>| {
        let g = &s.eval.signals;
        rec.t.push(s.t);
        rec.x.extend(s.x.iter());
        rec.u.extend(s.eval.u.iter());
        rec.sigma.extend(g.sigma.iter());
        rec.e.extend(g.e.iter());
        rec.gain.push(g.gain.magnitude(&g.e));
    };
    let outcome = run_sampled(
        plant,
        ctrl,
        &mut PerfectSensor,
        &mut observe,
        PerturbedState::new(x0),
        &cfg,
    )
    .map_err(value_error)?;
    if let Some(e) = cb.error.borrow_mut().take() {
        return Err(e);
    }
    let d = PyDict::new(cb.py);
    let stop = outcome.stop;
    d.set_item("dim", N)?;
    d.set_item("stop_reason", stop.name())?;
    d.set_item("stop_detail", stop.to_string())?;
    d.set_item("stopped_at", stop.time())?;
    d.set_item("samples", outcome.samples)?;
    d.set_item("callbacks", cb.calls.get())?;
    d.set_item("t", rec.t)?;
    d.set_item("x", rec.x)?;
    d.set_item("u", rec.u)?;
    d.set_item("sigma", rec.sigma)?;
    d.set_item("e", rec.e)?;
    d.set_item("gain", rec.gain)?;
    Ok(d)
}

/// Gains: the paper's (`P::paper()` as JSON) with the user's keys on top.
fn gains<P: serde::Serialize + serde::de::DeserializeOwned>(paper: &P, user: &str) -> PyResult<P> {
    let mut v = serde_json::to_value(paper).map_err(value_error)?;
    let overrides: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(user).map_err(|e| value_error(format!("params: {e}")))?;
    let obj = v.as_object_mut().expect("gains serialize as an object");
    for (k, val) in overrides {
        if !obj.contains_key(&k) {
            let known: Vec<&String> = obj.keys().collect();
            return Err(value_error(format!(
                "unknown parameter `{k}`: expected one of {known:?}"
            )));
        }
        obj.insert(k, val);
    }
    from_json(v)
}

fn from_json<P: serde::de::DeserializeOwned>(v: serde_json::Value) -> PyResult<P> {
    serde_json::from_value(v).map_err(|e| value_error(format!("params: {e}")))
}

fn vector<const N: usize>(name: &str, v: &[f64]) -> PyResult<SVector<f64, N>> {
    if v.len() != N {
        return Err(value_error(format!(
            "invalid {name}: {} numbers, expected {N} (the dimension of x0)",
            v.len()
        )));
    }
    Ok(SVector::from_column_slice(v))
}

/// Everything one simulation needs, before dispatching on the dimension.
struct Request<'a> {
    law: &'a str,
    params: &'a str,
    x0: &'a [f64],
    lower: Option<&'a [f64]>,
    upper: Option<&'a [f64]>,
    beta_lo: f64,
    t_end: f64,
    fs: f64,
}

fn simulate_n<'py, const N: usize>(
    cb: &Callbacks<'py>,
    q: &Request<'_>,
) -> PyResult<Bound<'py, PyDict>> {
    let x0 = vector::<N>("x0", q.x0)?;
    let bounds = match (q.lower, q.upper) {
        (Some(lo), Some(hi)) => Some((vector::<N>("lower", lo)?, vector::<N>("upper", hi)?)),
        (None, None) => None,
        _ => {
            return Err(value_error(
                "lower and upper go together (the box lower < x < upper)",
            ))
        }
    };
    let plant = PerturbedPlant::new(
        |x: &SVector<f64, N>, t: f64| cb.alpha(x, t),
        |x: &SVector<f64, N>, t: f64| cb.scalar("beta(x, t)", &cb.beta, x, Some(t)),
        |x: &SVector<f64, N>| cb.phi(x),
    );
    let model = FnModel::new(
        |x: &SVector<f64, N>| cb.phi(x),
        |x: &SVector<f64, N>| match &cb.alpha0 {
            Some(f) => cb.scalar("alpha0(x)", f, x, None),
            None => 0.0,
        },
        q.beta_lo,
    )
    .map_err(value_error)?;
    let logistic = || -> PyResult<LogisticBox<f64, N>> {
        let (lo, hi) = bounds
            .ok_or_else(|| value_error(format!("law {} needs the box: lower and upper", q.law)))?;
        LogisticBox::new(lo, hi).map_err(value_error)
    };
    match q.law {
        "9" => {
            let p = gains(&LeakageLawParams::<f64, N>::paper(), q.params)?;
            let ctrl = leakage_law(model, logistic()?, &p).map_err(value_error)?;
            run(cb, &plant, &ctrl, x0, bounds, q.t_end, q.fs)
        }
        "19" => {
            let p = gains(&LeakageLawParams::<f64, N>::paper(), q.params)?;
            let ctrl = leakage_law(model, IdentityMap, &p).map_err(value_error)?;
            run(cb, &plant, &ctrl, x0, bounds, q.t_end, q.fs)
        }
        "21" => {
            let p = gains(&BarrierLawParams::<f64, N>::paper(), q.params)?;
            let ctrl = barrier_law(model, logistic()?, &p).map_err(value_error)?;
            run(cb, &plant, &ctrl, x0, bounds, q.t_end, q.fs)
        }
        other => Err(value_error(format!(
            "unknown law `{other}`: expected one of 9, 19, 21"
        ))),
    }
}

/// Simulates the user's plant (Python callables) under `law` with `params` (JSON object of
/// gains over the paper's); the dimension is `len(x0)`, 1 to 6.
#[pyfunction]
#[pyo3(signature = (alpha, beta, phi, x0, law, params, lower, upper, alpha0, beta_lo, t_end, fs))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_plant<'py>(
    py: Python<'py>,
    alpha: Bound<'py, PyAny>,
    beta: Bound<'py, PyAny>,
    phi: Bound<'py, PyAny>,
    x0: Vec<f64>,
    law: &str,
    params: &str,
    lower: Option<Vec<f64>>,
    upper: Option<Vec<f64>>,
    alpha0: Option<Bound<'py, PyAny>>,
    beta_lo: f64,
    t_end: f64,
    fs: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let cb = Callbacks {
        py,
        alpha,
        beta,
        phi,
        alpha0,
        np_array: py.import("numpy")?.getattr("array")?,
        error: RefCell::new(None),
        calls: Cell::new(0),
    };
    let q = Request {
        law,
        params,
        x0: &x0,
        lower: lower.as_deref(),
        upper: upper.as_deref(),
        beta_lo,
        t_end,
        fs,
    };
    macro_rules! dispatch {
        ($($n:literal),*) => {
            match x0.len() {
                $($n => simulate_n::<$n>(&cb, &q),)*
                other => Err(value_error(format!(
                    "invalid x0: {other} numbers, expected a dimension of 1 to 6"
                ))),
            }
        };
    }
    dispatch!(1, 2, 3, 4, 5, 6)
}
