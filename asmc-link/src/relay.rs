//! A fault-injecting UDP relay on loopback, for tests and measurements: the plant talks to the
//! relay, the relay to the controller, and each frame on the way may be dropped, duplicated,
//! held back behind the next (reordered), delayed, corrupted (one bit flipped) or, for
//! measurements, replaced by NaN with a valid checksum; the sensor can fall silent after a
//! number of frames. Every choice is drawn from a seeded generator (SplitMix64), so a run is
//! reproducible up to the timing of the loopback.

use crate::frame::{encode_unchecked, Frame, Kind, MAX_FRAME_LEN};
use crate::LinkError;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Fault rates of one direction (probabilities per frame, each in `[0, 1]`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Faults {
    /// Drop the frame.
    pub drop: f64,
    /// Send it twice.
    pub duplicate: f64,
    /// Hold it back and send it after the next frame.
    pub reorder: f64,
    /// Delay it by [`delay`](Self::delay).
    pub delay_rate: f64,
    /// The delay of a delayed frame.
    pub delay: Duration,
    /// Flip one random bit.
    pub corrupt: f64,
    /// Replace a measurement's values by NaN (checksum valid).
    pub nan: f64,
    /// Drop every frame after this many (the sender falls silent).
    pub silent_after: Option<u64>,
}

impl Faults {
    /// No faults.
    pub fn none() -> Self {
        Self::default()
    }
}

/// What the relay did, per direction (`[plant to controller, controller to plant]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RelayReport {
    /// Frames received.
    pub received: [u64; 2],
    /// Frames forwarded (duplicates counted twice).
    pub forwarded: [u64; 2],
    /// Dropped (silence included).
    pub dropped: [u64; 2],
    /// Duplicated.
    pub duplicated: [u64; 2],
    /// Reordered.
    pub reordered: [u64; 2],
    /// Delayed.
    pub delayed: [u64; 2],
    /// Corrupted.
    pub corrupted: [u64; 2],
    /// Made NaN.
    pub nan: [u64; 2],
}

/// A running relay; [`finish`](Self::finish) stops it and gives its report.
#[derive(Debug)]
pub struct Relay {
    /// The address the plant sends to.
    pub plant_side: SocketAddr,
    stop: Arc<AtomicBool>,
    handle: JoinHandle<Result<RelayReport, LinkError>>,
}

/// SplitMix64: a small, well-known seeded generator.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// The next 64 bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// A uniform draw in `[0, 1)`.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

struct Pending {
    due: Instant,
    dir: usize,
    bytes: Vec<u8>,
}

impl Relay {
    /// Starts a relay to `controller` with faults `to_controller` (plant to controller) and
    /// `to_plant`, seeded with `seed`. It runs at most `max_time`.
    ///
    /// ```no_run
    /// use asmc_link::relay::{Faults, Relay};
    /// use std::time::Duration;
    /// let relay = Relay::start("127.0.0.1:40000".parse()?, Faults::none(), Faults::none(), 1,
    ///     Duration::from_secs(5))?;
    /// let report = relay.finish()?;
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn start(
        controller: SocketAddr,
        to_controller: Faults,
        to_plant: Faults,
        seed: u64,
        max_time: Duration,
    ) -> Result<Self, LinkError> {
        let plant_sock = UdpSocket::bind(("127.0.0.1", 0))?;
        let ctrl_sock = UdpSocket::bind(("127.0.0.1", 0))?;
        ctrl_sock.connect(controller)?;
        plant_sock.set_nonblocking(true)?;
        ctrl_sock.set_nonblocking(true)?;
        let plant_side = plant_sock.local_addr()?;
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let handle = std::thread::spawn(move || {
            run(
                plant_sock,
                ctrl_sock,
                [to_controller, to_plant],
                seed,
                max_time,
                &flag,
            )
        });
        Ok(Self {
            plant_side,
            stop,
            handle,
        })
    }

    /// Stops the relay (its sockets close) and returns what it did.
    pub fn finish(self) -> Result<RelayReport, LinkError> {
        self.stop.store(true, Ordering::Relaxed);
        self.handle
            .join()
            .map_err(|_| LinkError::Io(std::io::Error::other("relay thread panicked")))?
    }
}

fn run(
    plant_sock: UdpSocket,
    ctrl_sock: UdpSocket,
    faults: [Faults; 2],
    seed: u64,
    max_time: Duration,
    stop: &AtomicBool,
) -> Result<RelayReport, LinkError> {
    let mut rng = SplitMix64::new(seed);
    let mut report = RelayReport::default();
    let mut plant_addr: Option<SocketAddr> = None;
    let mut held: [Option<Vec<u8>>; 2] = [None, None];
    let mut pending: Vec<Pending> = Vec::new();
    let start = Instant::now();
    let mut buf = [0u8; 2048];
    let send = |dir: usize, bytes: &[u8], plant: Option<SocketAddr>| {
        let _ = match (dir, plant) {
            (0, _) => ctrl_sock.send(bytes),
            (_, Some(p)) => plant_sock.send_to(bytes, p),
            (_, None) => Ok(0),
        };
    };
    while !stop.load(Ordering::Relaxed) && start.elapsed() < max_time {
        let mut idle = true;
        // Due delayed frames.
        let now = Instant::now();
        let mut i = 0;
        while i < pending.len() {
            if pending[i].due <= now {
                let p = pending.swap_remove(i);
                send(p.dir, &p.bytes, plant_addr);
                report.forwarded[p.dir] += 1;
            } else {
                i += 1;
            }
        }
        for dir in 0..2 {
            let got = if dir == 0 {
                plant_sock.recv_from(&mut buf).map(|(n, a)| (n, Some(a)))
            } else {
                ctrl_sock.recv(&mut buf).map(|n| (n, None))
            };
            let (n, from) = match got {
                Ok(r) => r,
                Err(_) => continue,
            };
            idle = false;
            if let Some(a) = from {
                plant_addr = Some(a);
            }
            let f = &faults[dir];
            report.received[dir] += 1;
            let mut bytes = buf[..n].to_vec();
            if f.silent_after.is_some_and(|k| report.received[dir] > k) || rng.next_f64() < f.drop {
                report.dropped[dir] += 1;
                continue;
            }
            if rng.next_f64() < f.nan {
                if let Ok(fr) = Frame::decode(&bytes) {
                    if fr.kind == Kind::Measurement {
                        let nans = [f64::NAN; crate::MAX_VALUES];
                        let mut out = [0u8; MAX_FRAME_LEN];
                        let len = encode_unchecked(
                            fr.kind,
                            fr.session,
                            fr.seq,
                            fr.t,
                            &nans[..fr.values().len()],
                            &mut out,
                        );
                        bytes = out[..len].to_vec();
                        report.nan[dir] += 1;
                    }
                }
            }
            if rng.next_f64() < f.corrupt && !bytes.is_empty() {
                let bit = (rng.next_u64() % (bytes.len() as u64 * 8)) as usize;
                bytes[bit / 8] ^= 1 << (bit % 8);
                report.corrupted[dir] += 1;
            }
            let copies = if rng.next_f64() < f.duplicate {
                report.duplicated[dir] += 1;
                2
            } else {
                1
            };
            if rng.next_f64() < f.delay_rate {
                report.delayed[dir] += 1;
                for _ in 0..copies {
                    pending.push(Pending {
                        due: Instant::now() + f.delay,
                        dir,
                        bytes: bytes.clone(),
                    });
                }
                continue;
            }
            if held[dir].is_none() && rng.next_f64() < f.reorder {
                report.reordered[dir] += 1;
                held[dir] = Some(bytes);
                continue;
            }
            for _ in 0..copies {
                send(dir, &bytes, plant_addr);
                report.forwarded[dir] += 1;
            }
            if let Some(h) = held[dir].take() {
                send(dir, &h, plant_addr);
                report.forwarded[dir] += 1;
            }
        }
        if idle {
            std::thread::sleep(Duration::from_micros(100));
        }
    }
    Ok(report)
}
