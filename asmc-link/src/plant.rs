//! The plant side: [`RemoteController`], a [`FeedbackController`] whose every step is one
//! exchange over the link (a measurement frame out, a command frame back), so that the
//! sampled simulator of `asmc-core` runs the plant against a controller in another process
//! unchanged. Its fault policy is the actuator's: hold the last command for at most
//! `hold_max` samples, then command zero and latch a safe stop.

use crate::frame::{encode_unchecked, DecodeError, Frame, Kind, MAX_FRAME_LEN, MAX_VALUES};
use crate::wire::decode_control_error;
use crate::LinkError;
use asmc_core::switching::Gain;
use asmc_core::{ControlError, Evaluation, FeedbackController, Signals};
use nalgebra::SVector;
use std::cell::RefCell;
use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

/// How the plant is paced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clock {
    /// Lock step: each sample is sent as soon as the previous one is done; simulated time
    /// does not follow the wall clock.
    Virtual,
    /// Sample `k` is sent at wall time `start + (t_k - t_0)`.
    Real,
}

/// The plant side's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantLinkConfig {
    /// The plant's session identifier (a new one after each restart).
    pub session: u32,
    /// How long to wait for the command of a sample (wall time); with [`Clock::Real`] keep it
    /// under the period.
    pub reply_timeout: Duration,
    /// Samples the last command is held for at most when no valid command arrives; the next
    /// one commands zero and latches a safe stop.
    pub hold_max: u32,
    /// Pacing.
    pub clock: Clock,
}

/// Why the plant side stopped listening to the controller and commands zero.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SafeStop {
    /// No valid command for more than `hold_max` samples.
    NoCommand {
        /// The sample at which zero was first commanded.
        seq: u64,
    },
    /// The controller sent a stop frame (it shut down).
    PeerStopped {
        /// The sample.
        seq: u64,
    },
}

/// Counters and timings of the plant side.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlantLinkReport {
    /// Measurement frames sent.
    pub measurements: u64,
    /// Measurements not sent because a value was NaN or infinite (the sensor's fault).
    pub non_finite_measurements: u64,
    /// Commands accepted.
    pub commands: u64,
    /// Samples on which the last command was held.
    pub held: u64,
    /// Corrupt frames discarded.
    pub corrupt: u64,
    /// Frames with a non-finite value discarded.
    pub non_finite: u64,
    /// Commands of earlier samples (late, duplicated, reordered) or other sessions discarded.
    pub stale: u64,
    /// The last decode error, if any.
    pub last_decode_error: Option<DecodeError>,
    /// The safe stop, once latched.
    pub safe_stop: Option<SafeStop>,
    /// Round trip (measurement sent to command accepted) of every accepted command, in s.
    pub round_trips: Vec<f64>,
    /// With [`Clock::Real`]: how late each measurement left against its schedule, in s.
    pub send_lateness: Vec<f64>,
}

struct Inner {
    seq: u64,
    t0: Option<f64>,
    start: Instant,
    last_u: [f64; MAX_VALUES],
    held_in_row: u32,
    report: PlantLinkReport,
}

/// A controller in another process, reached over a UDP socket.
#[derive(Debug)]
pub struct RemoteController<const N: usize> {
    socket: UdpSocket,
    cfg: PlantLinkConfig,
    inner: RefCell<Inner>,
}

impl std::fmt::Debug for Inner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Inner")
            .field("seq", &self.seq)
            .field("report", &self.report)
            .finish_non_exhaustive()
    }
}

impl<const N: usize> RemoteController<N> {
    /// A controller at `controller`, through a socket bound to an ephemeral loopback port.
    /// Refuses `N > MAX_VALUES`.
    ///
    /// ```no_run
    /// use asmc_link::{Clock, PlantLinkConfig, RemoteController};
    /// use std::time::Duration;
    /// let cfg = PlantLinkConfig { session: 1, reply_timeout: Duration::from_millis(200),
    ///     hold_max: 3, clock: Clock::Virtual };
    /// let remote = RemoteController::<2>::connect("127.0.0.1:40000".parse()?, cfg)?;
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn connect(controller: SocketAddr, cfg: PlantLinkConfig) -> Result<Self, LinkError> {
        if N > MAX_VALUES {
            return Err(LinkError::TooManyChannels { n: N });
        }
        let socket = UdpSocket::bind(("127.0.0.1", 0))?;
        socket.connect(controller)?;
        Ok(Self {
            socket,
            cfg,
            inner: RefCell::new(Inner {
                seq: 0,
                t0: None,
                start: Instant::now(),
                last_u: [0.0; MAX_VALUES],
                held_in_row: 0,
                report: PlantLinkReport::default(),
            }),
        })
    }

    /// The counters so far.
    pub fn report(&self) -> PlantLinkReport {
        self.inner.borrow().report.clone()
    }

    /// Sends a stop frame: the session ends (the controller process exits).
    pub fn stop(&self) -> Result<(), LinkError> {
        let inner = self.inner.borrow();
        let f = Frame::new(Kind::Stop, self.cfg.session, inner.seq, 0.0, &[])?;
        let mut out = [0u8; MAX_FRAME_LEN];
        let n = f.encode(&mut out);
        match self.socket.send(&out[..n]) {
            Ok(_) => Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => Ok(()),
            Err(e) => Err(e.into()),
        }
    }

    /// One exchange: sends measurement `x` of the next sample at `t`, waits for its command.
    fn exchange(&self, t: f64, x: &SVector<f64, N>) -> Result<SVector<f64, N>, ControlError> {
        let mut inner = self.inner.borrow_mut();
        let inner = &mut *inner;
        let seq = inner.seq;
        inner.seq += 1;
        let command = |u: &[f64; MAX_VALUES]| SVector::<f64, N>::from_column_slice(&u[..N]);
        if inner.report.safe_stop.is_some() {
            return Ok(SVector::zeros());
        }
        let t0 = *inner.t0.get_or_insert(t);
        if self.cfg.clock == Clock::Real {
            let due = inner.start + Duration::from_secs_f64((t - t0).max(0.0));
            let now = Instant::now();
            if due > now {
                std::thread::sleep(due - now);
            }
            inner
                .report
                .send_lateness
                .push(Instant::now().saturating_duration_since(due).as_secs_f64());
        }
        let mut out = [0u8; MAX_FRAME_LEN];
        let sent = Instant::now();
        match Frame::new(Kind::Measurement, self.cfg.session, seq, t, x.as_slice()) {
            Ok(f) => {
                let n = f.encode(&mut out);
                inner.report.measurements += 1;
                // A refused send (the controller's port closed) is a lost frame: the hold
                // policy handles it.
                let _ = self.socket.send(&out[..n]);
            }
            Err(_) => inner.report.non_finite_measurements += 1,
        }
        let deadline = sent + self.cfg.reply_timeout;
        let mut buf = [0u8; 2048];
        loop {
            let now = Instant::now();
            if now >= deadline {
                break;
            }
            let _ = self.socket.set_read_timeout(Some(deadline - now));
            let n = match self.socket.recv(&mut buf) {
                Ok(n) => n,
                Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => {
                    // The controller's port is closed; wait out the deadline like a silence.
                    std::thread::sleep(deadline.saturating_duration_since(Instant::now()));
                    break;
                }
                Err(_) => break,
            };
            let f = match Frame::decode(&buf[..n]) {
                Ok(f) => f,
                Err(e) => {
                    match e {
                        DecodeError::NonFinite { .. } => inner.report.non_finite += 1,
                        _ => inner.report.corrupt += 1,
                    }
                    inner.report.last_decode_error = Some(e);
                    continue;
                }
            };
            if f.session != self.cfg.session {
                inner.report.stale += 1;
                continue;
            }
            match f.kind {
                Kind::Stop => {
                    inner.report.safe_stop = Some(SafeStop::PeerStopped { seq });
                    return Ok(SVector::zeros());
                }
                Kind::Command if f.seq == seq && f.values().len() == N => {
                    inner.report.commands += 1;
                    inner.report.round_trips.push(sent.elapsed().as_secs_f64());
                    inner.last_u[..N].copy_from_slice(f.values());
                    inner.held_in_row = 0;
                    return Ok(command(&inner.last_u));
                }
                Kind::ControllerError if f.seq == seq => {
                    if let Some(e) = decode_control_error(f.values()) {
                        return Err(e);
                    }
                    inner.report.corrupt += 1;
                }
                _ => inner.report.stale += 1,
            }
        }
        if inner.held_in_row >= self.cfg.hold_max {
            inner.report.safe_stop = Some(SafeStop::NoCommand { seq });
            return Ok(SVector::zeros());
        }
        inner.held_in_row += 1;
        inner.report.held += 1;
        Ok(command(&inner.last_u))
    }
}

/// Sends a frame with a raw payload (NaN allowed) through `socket`: for fault tests.
pub fn send_raw(
    socket: &UdpSocket,
    to: SocketAddr,
    kind: Kind,
    session: u32,
    seq: u64,
    t: f64,
    values: &[f64],
) -> Result<(), LinkError> {
    let mut out = [0u8; MAX_FRAME_LEN];
    let n = encode_unchecked(kind, session, seq, t, values, &mut out);
    socket.send_to(&out[..n], to)?;
    Ok(())
}

fn zero_signals<const N: usize>() -> Signals<f64, N> {
    Signals {
        zeta: SVector::zeros(),
        chi: SVector::zeros(),
        sigma: SVector::zeros(),
        kappa: SVector::zeros(),
        e: SVector::zeros(),
        gain: Gain::Scalar(0.0),
        h: 0.0,
        f_norm: 0.0,
        v: SVector::zeros(),
        restarted: false,
        clamped: false,
    }
}

/// The remote controller as the simulator sees it: no state of its own (the controller's
/// state lives in the other process), the command of the exchange, zero signals (the
/// controller's signals stay on its side). Each [`evaluate`](FeedbackController::evaluate)
/// is one sample: the simulator's forward-Euler loop calls it once per sample.
impl<const N: usize> FeedbackController<f64, N> for RemoteController<N> {
    type State = ();

    fn initial_state(&self, _t0: f64, _x0: &SVector<f64, N>) -> Result<(), ControlError> {
        Ok(())
    }

    fn evaluate(
        &self,
        t: f64,
        x: &SVector<f64, N>,
        _state: &(),
    ) -> Result<Evaluation<f64, N, ()>, ControlError> {
        let u = self.exchange(t, x)?;
        Ok(Evaluation {
            u,
            state: (),
            derivative: (),
            signals: zero_signals(),
        })
    }
}
