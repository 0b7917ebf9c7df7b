//! What a check accumulates along one run, continuous ([`crate::check`]) or sampled
//! ([`crate::sampled`]): the sink over the certificate's and the generic claims, the
//! certificate's memory, `sup ||u||`, and the report at the end.

use crate::certificate::{Certificate, ClaimSink, ClaimSpec, FlowPoint};
use crate::check::{CheckError, TrajectoryReport, GENERIC_CLAIMS};
use crate::plant::BoxParams;
use asmc_core::real::to_f64;
use asmc_core::sim::{Outcome, Sample, Stop};
use asmc_core::{ControlError, Plant, Real};
use nalgebra::SVector;

/// What a check accumulates along one run (continuous or sampled): the sink over the
/// certificate's and the generic claims, the certificate's memory, `sup ||u||`.
pub(crate) struct ClaimRun<'b, const N: usize, M> {
    sink: ClaimSink,
    constraint: Option<&'b BoxParams<N>>,
    u_max: Option<f64>,
    n_cert: usize,
    i_invariance: Option<usize>,
    i_horizon: usize,
    i_control: Option<usize>,
    memory: Option<M>,
    u_sup: f64,
    last_x: SVector<f64, N>,
    rate_error: Option<CheckError>,
}

impl<'b, const N: usize, M> ClaimRun<'b, N, M> {
    pub(crate) fn new<T: Real, K: Certificate<N, T, Memory = M>>(
        cert: &K,
        constraint: Option<&'b BoxParams<N>>,
        u_max: Option<f64>,
        atol: f64,
        rtol: f64,
    ) -> Self {
        let n_cert = cert.claims().len();
        let mut specs: Vec<ClaimSpec> = cert.claims().to_vec();
        // The index of each generic claim that is asserted; one that is not is not reported.
        let mut push = |spec: ClaimSpec| {
            specs.push(spec);
            specs.len() - 1
        };
        let i_invariance = constraint.is_some().then(|| push(GENERIC_CLAIMS[0]));
        let i_horizon = push(GENERIC_CLAIMS[1]);
        let i_control = u_max.is_some().then(|| push(GENERIC_CLAIMS[2]));
        Self {
            sink: ClaimSink::new(&specs, atol, rtol),
            constraint,
            u_max,
            n_cert,
            i_invariance,
            i_horizon,
            i_control,
            memory: None,
            u_sup: 0.0,
            last_x: SVector::zeros(),
            rate_error: None,
        }
    }

    /// One observed point: the certificate's claims at the exact `xdot`, then the generic ones.
    /// A plant without an output rate stops the run (the error is returned by `finish`).
    pub(crate) fn observe<T, P, CS, K>(
        &mut self,
        plant: &P,
        cert: &K,
        s: &Sample<'_, T, N, P::State, CS>,
    ) -> core::ops::ControlFlow<()>
    where
        T: Real,
        P: Plant<T, N>,
        K: Certificate<N, T, State = CS, Memory = M>,
    {
        let latched = plant.apply_command(s.t, s.plant, &s.eval.u);
        let xdot = match plant.output_rate(s.t, &latched) {
            Ok(v) => v,
            Err(source) => {
                self.rate_error.get_or_insert(CheckError::OutputRate {
                    t: to_f64(s.t),
                    source,
                });
                return core::ops::ControlFlow::Break(());
            }
        };
        let p = FlowPoint {
            t: s.t,
            x: s.x,
            xdot,
            eval: s.eval,
        };
        let x = s.x.map(to_f64);
        let sink = &mut self.sink;
        sink.at(to_f64(s.t), &x);
        let mem = self.memory.get_or_insert_with(|| cert.start(&p));
        // The generic claims are closed to the certificate.
        sink.open_claims(self.n_cert);
        cert.check(&p, mem, sink);
        sink.open_claims(usize::MAX);
        if let (Some(b), Some(i)) = (self.constraint, self.i_invariance) {
            sink.check(i, 0.0, b.margin(&x));
        }
        let un = s.eval.u.map(to_f64).norm();
        self.u_sup = self.u_sup.max(un);
        if let (Some(um), Some(i)) = (self.u_max, self.i_control) {
            sink.check(i, un, um);
        }
        self.last_x = x;
        core::ops::ControlFlow::Continue(())
    }

    /// The exit point (if the run left the box), the horizon, and the report.
    pub(crate) fn finish(
        mut self,
        out: &Outcome,
        t_end: f64,
    ) -> Result<TrajectoryReport, CheckError> {
        if let Some(e) = self.rate_error.take() {
            return Err(e);
        }
        let sink = &mut self.sink;
        // An exit from the box stops the run: record the exit point's (negative) margin.
        if let (Some(b), Some(i)) = (self.constraint, self.i_invariance) {
            let exit = match out.stop {
                Stop::ConstraintViolated {
                    t,
                    component,
                    value,
                    ..
                }
                | Stop::Controller(ControlError::OutsideConstraint {
                    t,
                    component,
                    value,
                    ..
                }) => Some((t, component, value)),
                _ => None,
            };
            if let Some((t, k, value)) = exit {
                let lam = b.delta2[k] - b.delta1[k];
                let m = (value - b.delta1[k]).min(b.delta2[k] - value) / lam;
                let mut x = self.last_x;
                x[k] = value;
                sink.at(t, &x);
                sink.check(i, 0.0, m.min(0.0));
            }
        }
        // Existence on the horizon is what the stop says, not a comparison of times.
        let completed = matches!(out.stop, Stop::Completed);
        let t_stop = if completed {
            t_end
        } else {
            out.stop.time().unwrap_or(out.t_end)
        };
        sink.at(t_stop, &self.last_x);
        sink.check_verdict(self.i_horizon, completed, t_end, t_stop)?;
        Ok(TrajectoryReport {
            claims: self.sink.finish()?,
            stop: out.stop.name().to_string(),
            stop_detail: out.stop.to_string(),
            t_reached: out.t_end,
            points: out.samples,
            steps: out.steps.accepted,
            u_sup: self.u_sup,
            refined: false,
            forced_steps: out.steps.forced,
            first_forced_at: out.steps.first_forced_at,
        })
    }
}
