//! The controller side: [`serve`] runs a [`FeedbackController`] behind a UDP socket, one step
//! per measurement frame, one command frame back, with the fault policies of the
//! [crate docs](crate).

use crate::frame::{DecodeError, Frame, Kind, MAX_FRAME_LEN};
use crate::wire::encode_control_error;
use crate::LinkError;
use asmc_core::{ControlError, FeedbackController};
use nalgebra::SVector;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The controller loop's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerConfig {
    /// The control period `1/fs` (s): the `dt` of every step.
    pub period: f64,
    /// Missed measurements bridged with the last one (catch-up steps) at most; also the plant's
    /// hold limit in [`crate::PlantLinkConfig`].
    pub hold_max: u32,
    /// Wall time without a valid measurement in a running session after which the controller
    /// sends a zero command and ends the session with a safe stop (the sensor fell silent).
    pub silence: Duration,
    /// Wall time without any session after which the loop ends (the peer is lost).
    pub idle: Duration,
    /// Whether a stop frame ends the loop (a process) or only the session (a server).
    pub exit_on_stop: bool,
    /// The most datagrams the loop reads before it ends (a bound for tests).
    pub max_frames: u64,
}

impl ControllerConfig {
    /// Settings for rate `fs` (Hz): hold at most 3 periods, silence 0.5 s, idle 2 s, exit on
    /// stop, at most 10^8 frames. Refuses a non-positive or non-finite rate.
    ///
    /// ```
    /// let cfg = asmc_link::ControllerConfig::new(30.0)?;
    /// assert_eq!(cfg.period, 1.0 / 30.0);
    /// assert!(asmc_link::ControllerConfig::new(0.0).is_err());
    /// # Ok::<(), asmc_core::ParamError>(())
    /// ```
    pub fn new(fs: f64) -> Result<Self, asmc_core::ParamError> {
        asmc_core::validate::positive("fs", fs)?;
        Ok(Self {
            period: 1.0 / fs,
            hold_max: 3,
            silence: Duration::from_millis(500),
            idle: Duration::from_secs(2),
            exit_on_stop: true,
            max_frames: 100_000_000,
        })
    }
}

/// Why the controller ended a session.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SessionEnd {
    /// The plant sent a stop frame.
    Stopped,
    /// A frame of a new session arrived: the plant restarted.
    Restarted,
    /// The control step failed; the error was sent to the plant.
    ControllerError(ControlError),
    /// No valid measurement for [`ControllerConfig::silence`]: a zero command was sent.
    SafeStopSilence {
        /// The last accepted sample.
        last_seq: u64,
    },
    /// The step gave a non-finite command: a zero command was sent instead (never a NaN).
    SafeStopNonFinite {
        /// The sample.
        seq: u64,
    },
    /// The loop ended with the session running.
    LoopEnded,
}

/// One session of the controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SessionReport {
    /// The plant's session identifier.
    pub session: u32,
    /// Steps on received measurements.
    pub steps: u64,
    /// Catch-up steps with the last measurement held, for missed samples.
    pub held_steps: u64,
    /// How it ended.
    pub end: SessionEnd,
}

/// Why the loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoopEnd {
    /// A stop frame (with [`ControllerConfig::exit_on_stop`]).
    StopFrame,
    /// No session for [`ControllerConfig::idle`]: the peer is lost.
    Idle,
    /// [`ControllerConfig::max_frames`] read.
    MaxFrames,
    /// The shutdown flag was set (a signal).
    Shutdown,
}

/// Frames the controller discarded, by reason.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Discards {
    /// Not a valid frame (bad magic, version, length, checksum, kind).
    pub corrupt: u64,
    /// A valid frame with a NaN or infinite value (a faulty sensor).
    pub non_finite: u64,
    /// A sample already answered (sequence number seen).
    pub duplicate: u64,
    /// A sample older than the last answered (out of order, late).
    pub stale: u64,
    /// A frame of a session already ended.
    pub ended_session: u64,
    /// A frame the controller does not take (a command, wrong payload size).
    pub unexpected: u64,
}

/// What the controller loop did.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerReport {
    /// Datagrams read.
    pub frames: u64,
    /// Command frames sent (zero commands of safe stops included).
    pub commands: u64,
    /// Discarded frames.
    pub discards: Discards,
    /// The last decode error seen, if any.
    pub last_decode_error: Option<DecodeError>,
    /// The sessions, in order.
    pub sessions: Vec<SessionReport>,
    /// Why the loop ended.
    pub end: LoopEnd,
}

struct Active<S, const N: usize> {
    session: u32,
    seq: u64,
    state: S,
    x: SVector<f64, N>,
    last_valid: Instant,
    peer: SocketAddr,
    steps: u64,
    held_steps: u64,
}

/// Runs `ctrl` behind `socket` until a stop frame, the peer's loss, `max_frames` or `shutdown`.
///
/// Per measurement frame `k` of session `s`, from any address (the reply goes to the sender):
/// a new `s` initialises the controller on that measurement (ending the previous session as
/// [`SessionEnd::Restarted`]); a `k` already answered or older is discarded; a gap of `g`
/// missed samples is bridged by `min(g, hold_max)` steps on the last measurement; then one
/// [`FeedbackController::step`] with `dt = period` and its command is sent with the same `k`.
/// Corrupt and non-finite frames are discarded. Returns `Err` for socket errors, `N >`
/// [`MAX_VALUES`](crate::MAX_VALUES) and a period the controller refuses
/// ([`FeedbackController::check_step`]).
pub fn serve<C: FeedbackController<f64, N>, const N: usize>(
    socket: &UdpSocket,
    ctrl: &C,
    cfg: &ControllerConfig,
    shutdown: Option<&AtomicBool>,
) -> Result<ControllerReport, LinkError> {
    if N > crate::MAX_VALUES {
        return Err(LinkError::TooManyChannels { n: N });
    }
    ctrl.check_step(cfg.period)?;
    let tick = cfg
        .silence
        .min(cfg.idle)
        .min(Duration::from_millis(50))
        .max(Duration::from_millis(1));
    socket.set_read_timeout(Some(tick))?;
    let mut report = ControllerReport {
        frames: 0,
        commands: 0,
        discards: Discards::default(),
        last_decode_error: None,
        sessions: Vec::new(),
        end: LoopEnd::Idle,
    };
    let mut active: Option<Active<C::State, N>> = None;
    let mut ended: Option<u32> = None;
    let mut last_activity = Instant::now();
    let mut buf = [0u8; 2048];
    let mut out = [0u8; MAX_FRAME_LEN];
    let mut send = |frame: &Frame, to: SocketAddr, report: &mut ControllerReport| {
        let n = frame.encode(&mut out);
        if frame.kind == Kind::Command {
            report.commands += 1;
        }
        // A send error on loopback (the peer's port closed) is the peer's loss: timeouts see it.
        let _ = socket.send_to(&out[..n], to);
    };
    let end_session = |a: Active<C::State, N>, end: SessionEnd, report: &mut ControllerReport| {
        report.sessions.push(SessionReport {
            session: a.session,
            steps: a.steps,
            held_steps: a.held_steps,
            end,
        });
        a.session
    };
    let zeros = [0.0; N];
    loop {
        if shutdown.is_some_and(|f| f.load(Ordering::Relaxed)) {
            report.end = LoopEnd::Shutdown;
            break;
        }
        if report.frames >= cfg.max_frames {
            report.end = LoopEnd::MaxFrames;
            break;
        }
        // The sensor fell silent (no valid measurement, whatever else arrives).
        if active
            .as_ref()
            .is_some_and(|a| a.last_valid.elapsed() >= cfg.silence)
        {
            let a = active.take().expect("checked");
            let f = Frame::new(Kind::Command, a.session, a.seq.wrapping_add(1), 0.0, &zeros)
                .expect("zeros are finite");
            send(&f, a.peer, &mut report);
            let last_seq = a.seq;
            ended = Some(end_session(
                a,
                SessionEnd::SafeStopSilence { last_seq },
                &mut report,
            ));
            last_activity = Instant::now();
        }
        if active.is_none() && last_activity.elapsed() >= cfg.idle {
            report.end = LoopEnd::Idle;
            break;
        }
        let (n, src) = match socket.recv_from(&mut buf) {
            Ok(r) => r,
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock
                        | std::io::ErrorKind::TimedOut
                        | std::io::ErrorKind::ConnectionRefused
                ) =>
            {
                continue;
            }
            Err(e) => return Err(e.into()),
        };
        report.frames += 1;
        let frame = match Frame::decode(&buf[..n]) {
            Ok(f) => f,
            Err(e) => {
                match e {
                    DecodeError::NonFinite { .. } => report.discards.non_finite += 1,
                    _ => report.discards.corrupt += 1,
                }
                report.last_decode_error = Some(e);
                continue;
            }
        };
        if ended == Some(frame.session) && frame.kind != Kind::Stop {
            report.discards.ended_session += 1;
            continue;
        }
        match frame.kind {
            Kind::Stop => {
                if let Some(a) = active.take() {
                    if a.session == frame.session {
                        ended = Some(end_session(a, SessionEnd::Stopped, &mut report));
                    } else {
                        active = Some(a);
                        report.discards.unexpected += 1;
                        continue;
                    }
                }
                last_activity = Instant::now();
                if cfg.exit_on_stop {
                    report.end = LoopEnd::StopFrame;
                    break;
                }
                continue;
            }
            Kind::Measurement if frame.values().len() == N => {}
            _ => {
                report.discards.unexpected += 1;
                continue;
            }
        }
        let x = SVector::<f64, N>::from_column_slice(frame.values());
        let (t, seq) = (frame.t, frame.seq);
        let mut a = match active.take() {
            Some(a) if a.session == frame.session => {
                if seq == a.seq {
                    report.discards.duplicate += 1;
                    active = Some(a);
                    continue;
                }
                if seq < a.seq {
                    report.discards.stale += 1;
                    active = Some(a);
                    continue;
                }
                let mut a = a;
                // Catch up on missed samples with the last measurement held.
                let gap = (seq - a.seq - 1).min(u64::from(cfg.hold_max));
                let mut failed = None;
                for j in (1..=gap).rev() {
                    let tj = t - j as f64 * cfg.period;
                    match ctrl.step(tj, &a.x, &a.state, cfg.period) {
                        Ok((_, next)) => {
                            a.state = next;
                            a.held_steps += 1;
                        }
                        Err(e) => {
                            failed = Some(e);
                            break;
                        }
                    }
                }
                if let Some(e) = failed {
                    let f = Frame::new(
                        Kind::ControllerError,
                        a.session,
                        seq,
                        t,
                        &encode_control_error(&e),
                    )
                    .expect("encode_control_error writes finite values");
                    send(&f, src, &mut report);
                    ended = Some(end_session(a, SessionEnd::ControllerError(e), &mut report));
                    continue;
                }
                a
            }
            previous => {
                if let Some(p) = previous {
                    end_session(p, SessionEnd::Restarted, &mut report);
                }
                match ctrl.initial_state(t, &x) {
                    Ok(state) => Active {
                        session: frame.session,
                        seq,
                        state,
                        x,
                        last_valid: Instant::now(),
                        peer: src,
                        steps: 0,
                        held_steps: 0,
                    },
                    Err(e) => {
                        let f = Frame::new(
                            Kind::ControllerError,
                            frame.session,
                            seq,
                            t,
                            &encode_control_error(&e),
                        )
                        .expect("encode_control_error writes finite values");
                        send(&f, src, &mut report);
                        report.sessions.push(SessionReport {
                            session: frame.session,
                            steps: 0,
                            held_steps: 0,
                            end: SessionEnd::ControllerError(e),
                        });
                        ended = Some(frame.session);
                        continue;
                    }
                }
            }
        };
        a.seq = seq;
        a.x = x;
        a.peer = src;
        a.last_valid = Instant::now();
        last_activity = a.last_valid;
        match ctrl.step(t, &x, &a.state, cfg.period) {
            Ok((ev, next)) if ev.u.iter().all(|v| v.is_finite()) => {
                let f = Frame::new(Kind::Command, a.session, seq, t, ev.u.as_slice())
                    .expect("a finite command of N <= MAX_VALUES values");
                send(&f, src, &mut report);
                a.state = next;
                a.steps += 1;
                active = Some(a);
            }
            Ok(_) => {
                let f =
                    Frame::new(Kind::Command, a.session, seq, t, &zeros).expect("zeros are finite");
                send(&f, src, &mut report);
                ended = Some(end_session(
                    a,
                    SessionEnd::SafeStopNonFinite { seq },
                    &mut report,
                ));
            }
            Err(e) => {
                let f = Frame::new(
                    Kind::ControllerError,
                    a.session,
                    seq,
                    t,
                    &encode_control_error(&e),
                )
                .expect("encode_control_error writes finite values");
                send(&f, src, &mut report);
                ended = Some(end_session(a, SessionEnd::ControllerError(e), &mut report));
            }
        }
    }
    if let Some(a) = active.take() {
        if report.end == LoopEnd::Shutdown {
            let f = Frame::new(Kind::Stop, a.session, a.seq.wrapping_add(1), 0.0, &[])
                .expect("no payload");
            send(&f, a.peer, &mut report);
        }
        end_session(a, SessionEnd::LoopEnded, &mut report);
    }
    Ok(report)
}
