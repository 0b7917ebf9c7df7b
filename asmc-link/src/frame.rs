//! The frame format (version 1) and its codec.
//!
//! One frame is one UDP datagram, all integers and floats little-endian:
//!
//! | bytes | field | meaning |
//! |---|---|---|
//! | 0..4 | magic | `b"ASMC"` |
//! | 4 | version | [`VERSION`] (1) |
//! | 5 | kind | [`Kind`]: 1 measurement, 2 command, 3 controller error, 4 stop |
//! | 6 | count | number `n` of payload values, at most [`MAX_VALUES`] |
//! | 7 | reserved | 0 |
//! | 8..12 | session | the plant's run (a new value after a restart) |
//! | 12..20 | seq | sample index `k` of the run; a command answers the measurement of the same `k` |
//! | 20..28 | t | the sample instant `t_k` (s, f64), on the plant's clock |
//! | 28..28+8n | payload | `n` f64 values (measurement `x`, command `u`, or an error's fields) |
//! | 28+8n..32+8n | crc | CRC-32 (IEEE) of bytes `0..28+8n` |
//!
//! Decoding checks, in order: length, magic, version, count against the length, checksum, kind,
//! reserved byte, and that `t` and every payload value are finite. Every single-bit error is
//! caught (by the CRC if no earlier check catches it; tested for every bit of sample frames).
//! f64 rather than f32: the controller runs in f64 and the cross-process loop must reproduce
//! the in-process run bit for bit; 8 extra bytes per value do not matter on a link.

use crate::crc::crc32;

/// The frame magic.
pub const MAGIC: [u8; 4] = *b"ASMC";
/// The frame format version this crate writes and reads.
pub const VERSION: u8 = 1;
/// The most payload values a frame carries.
pub const MAX_VALUES: usize = 16;
/// Bytes before the payload.
pub const HEADER_LEN: usize = 28;
/// Bytes of the checksum.
pub const CRC_LEN: usize = 4;
/// The largest frame: header, [`MAX_VALUES`] values and the checksum.
pub const MAX_FRAME_LEN: usize = HEADER_LEN + 8 * MAX_VALUES + CRC_LEN;

/// What a frame carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Kind {
    /// Plant to controller: the measured output `x` at sample `seq`.
    Measurement = 1,
    /// Controller to plant: the command `u` for sample `seq`.
    Command = 2,
    /// Controller to plant: the control step failed at sample `seq`; the payload is the
    /// error ([`crate::encode_control_error`]).
    ControllerError = 3,
    /// Either way: the sender ends the session (no payload).
    Stop = 4,
}

impl Kind {
    fn from_byte(b: u8) -> Option<Self> {
        match b {
            1 => Some(Kind::Measurement),
            2 => Some(Kind::Command),
            3 => Some(Kind::ControllerError),
            4 => Some(Kind::Stop),
            _ => None,
        }
    }
}

/// One frame, decoded. Fixed size, no allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// What it carries.
    pub kind: Kind,
    /// The plant's session (run) identifier.
    pub session: u32,
    /// The sample index.
    pub seq: u64,
    /// The sample instant (s).
    pub t: f64,
    values: [f64; MAX_VALUES],
    count: u8,
}

/// Why a frame could not be encoded.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum EncodeError {
    /// More payload values than a frame holds.
    #[error("payload of {count} values: must be at most {MAX_VALUES}")]
    TooManyValues {
        /// The number given.
        count: usize,
    },
    /// A payload value (or `t`) is NaN or infinite: never sent.
    #[error("payload value {index:?} = {value}: must be finite (a NaN or infinite value is never sent; None is the time t)")]
    NonFinite {
        /// Its index in the payload (`None`: the time `t`).
        index: Option<usize>,
        /// The value.
        value: f64,
    },
}

/// Why received bytes are not a valid frame.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum DecodeError {
    /// Shorter than a frame without payload.
    #[error("frame of {len} bytes: must be at least {} bytes", HEADER_LEN + CRC_LEN)]
    TooShort {
        /// Bytes received.
        len: usize,
    },
    /// Not an asmc frame.
    #[error("magic {found:?}: must be {MAGIC:?} (\"ASMC\")")]
    BadMagic {
        /// The first four bytes.
        found: [u8; 4],
    },
    /// A format version this build does not read.
    #[error("version {found}: must be {VERSION}")]
    BadVersion {
        /// The version byte.
        found: u8,
    },
    /// The length does not match the value count.
    #[error(
        "frame of {len} bytes with count {count}: must be {expected} bytes (count <= {MAX_VALUES})"
    )]
    BadLength {
        /// Bytes received.
        len: usize,
        /// The count byte.
        count: u8,
        /// The length the count implies.
        expected: usize,
    },
    /// The checksum does not match: the frame was corrupted.
    #[error("checksum {found:#010x}: must be {computed:#010x} (the CRC-32 of the frame)")]
    Checksum {
        /// The checksum in the frame.
        found: u32,
        /// The checksum of the bytes received.
        computed: u32,
    },
    /// An unknown kind byte.
    #[error(
        "kind {found}: must be 1 (measurement), 2 (command), 3 (controller error) or 4 (stop)"
    )]
    BadKind {
        /// The kind byte.
        found: u8,
    },
    /// The reserved byte is not zero.
    #[error("reserved byte {found}: must be 0")]
    BadReserved {
        /// The byte.
        found: u8,
    },
    /// `t` or a payload value is NaN or infinite.
    #[error("payload value {index:?} = {value}: must be finite (None is the time t)")]
    NonFinite {
        /// Its index in the payload (`None`: the time `t`).
        index: Option<usize>,
        /// The value.
        value: f64,
    },
}

impl Frame {
    /// A frame with payload `values`; refuses more than [`MAX_VALUES`] values and any
    /// non-finite value or time.
    ///
    /// ```
    /// use asmc_link::{Frame, Kind};
    /// let f = Frame::new(Kind::Measurement, 7, 3, 0.1, &[0.25, -0.5])?;
    /// assert_eq!(f.values(), &[0.25, -0.5]);
    /// assert!(Frame::new(Kind::Command, 7, 3, 0.1, &[f64::NAN]).is_err());
    /// # Ok::<(), asmc_link::EncodeError>(())
    /// ```
    pub fn new(
        kind: Kind,
        session: u32,
        seq: u64,
        t: f64,
        values: &[f64],
    ) -> Result<Self, EncodeError> {
        if values.len() > MAX_VALUES {
            return Err(EncodeError::TooManyValues {
                count: values.len(),
            });
        }
        if !t.is_finite() {
            return Err(EncodeError::NonFinite {
                index: None,
                value: t,
            });
        }
        if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(EncodeError::NonFinite {
                index: Some(index),
                value,
            });
        }
        let mut v = [0.0; MAX_VALUES];
        v[..values.len()].copy_from_slice(values);
        Ok(Self {
            kind,
            session,
            seq,
            t,
            values: v,
            count: values.len() as u8,
        })
    }

    /// The payload.
    pub fn values(&self) -> &[f64] {
        &self.values[..usize::from(self.count)]
    }

    /// The encoded length of this frame.
    pub fn len(&self) -> usize {
        HEADER_LEN + 8 * usize::from(self.count) + CRC_LEN
    }

    /// Whether the payload is empty.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Writes the frame into `buf` and returns the bytes written (its [`len`](Self::len)).
    ///
    /// ```
    /// use asmc_link::{Frame, Kind, MAX_FRAME_LEN};
    /// let f = Frame::new(Kind::Command, 1, 0, 0.0, &[1.0, 2.0])?;
    /// let mut buf = [0u8; MAX_FRAME_LEN];
    /// let n = f.encode(&mut buf);
    /// assert_eq!(Frame::decode(&buf[..n]), Ok(f));
    /// # Ok::<(), asmc_link::EncodeError>(())
    /// ```
    pub fn encode(&self, buf: &mut [u8; MAX_FRAME_LEN]) -> usize {
        buf[0..4].copy_from_slice(&MAGIC);
        buf[4] = VERSION;
        buf[5] = self.kind as u8;
        buf[6] = self.count;
        buf[7] = 0;
        buf[8..12].copy_from_slice(&self.session.to_le_bytes());
        buf[12..20].copy_from_slice(&self.seq.to_le_bytes());
        buf[20..28].copy_from_slice(&self.t.to_le_bytes());
        let mut at = HEADER_LEN;
        for v in self.values() {
            buf[at..at + 8].copy_from_slice(&v.to_le_bytes());
            at += 8;
        }
        let crc = crc32(&buf[..at]);
        buf[at..at + CRC_LEN].copy_from_slice(&crc.to_le_bytes());
        at + CRC_LEN
    }

    /// Reads a frame, checking it as the [module docs](self) say.
    pub fn decode(bytes: &[u8]) -> Result<Self, DecodeError> {
        let len = bytes.len();
        if len < HEADER_LEN + CRC_LEN {
            return Err(DecodeError::TooShort { len });
        }
        let magic = [bytes[0], bytes[1], bytes[2], bytes[3]];
        if magic != MAGIC {
            return Err(DecodeError::BadMagic { found: magic });
        }
        if bytes[4] != VERSION {
            return Err(DecodeError::BadVersion { found: bytes[4] });
        }
        let count = bytes[6];
        let expected = HEADER_LEN + 8 * usize::from(count) + CRC_LEN;
        if usize::from(count) > MAX_VALUES || len != expected {
            return Err(DecodeError::BadLength {
                len,
                count,
                expected,
            });
        }
        let body = len - CRC_LEN;
        let found = u32::from_le_bytes(bytes[body..].try_into().expect("4 bytes"));
        let computed = crc32(&bytes[..body]);
        if found != computed {
            return Err(DecodeError::Checksum { found, computed });
        }
        let kind = Kind::from_byte(bytes[5]).ok_or(DecodeError::BadKind { found: bytes[5] })?;
        if bytes[7] != 0 {
            return Err(DecodeError::BadReserved { found: bytes[7] });
        }
        let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().expect("8 bytes"));
        let session = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
        let seq = u64_at(12);
        let t = f64::from_bits(u64_at(20));
        if !t.is_finite() {
            return Err(DecodeError::NonFinite {
                index: None,
                value: t,
            });
        }
        let mut values = [0.0; MAX_VALUES];
        for (i, v) in values.iter_mut().take(usize::from(count)).enumerate() {
            *v = f64::from_bits(u64_at(HEADER_LEN + 8 * i));
            if !v.is_finite() {
                return Err(DecodeError::NonFinite {
                    index: Some(i),
                    value: *v,
                });
            }
        }
        Ok(Self {
            kind,
            session,
            seq,
            t,
            values,
            count,
        })
    }
}

/// Writes a frame with arbitrary (possibly non-finite) payload, for fault injection: a sensor
/// that reports NaN. Frames built by [`Frame::new`] never carry one.
pub fn encode_unchecked(
    kind: Kind,
    session: u32,
    seq: u64,
    t: f64,
    values: &[f64],
    buf: &mut [u8; MAX_FRAME_LEN],
) -> usize {
    let zeros = [0.0; MAX_VALUES];
    let n = values.len().min(MAX_VALUES);
    let f = Frame::new(kind, session, seq, 0.0, &zeros[..n]).expect("zeros are finite");
    let len = f.encode(buf);
    buf[20..28].copy_from_slice(&t.to_le_bytes());
    for (i, v) in values.iter().take(n).enumerate() {
        buf[HEADER_LEN + 8 * i..HEADER_LEN + 8 * i + 8].copy_from_slice(&v.to_le_bytes());
    }
    let body = len - CRC_LEN;
    let crc = crc32(&buf[..body]);
    buf[body..len].copy_from_slice(&crc.to_le_bytes());
    len
}
