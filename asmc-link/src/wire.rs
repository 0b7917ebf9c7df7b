//! A controller error on the wire: [`ControlError`] as the payload of a
//! [`Kind::ControllerError`](crate::Kind::ControllerError) frame, so that a run across the link
//! stops with the same error as the run in one process.
//!
//! Payload: `[code, t, a, b, c, d]` with code 0 `OutsideConstraint {t, component, value, lower,
//! upper}`, 1 `SingularRegressor {t, det, rcond, rcond_min}`, 2 `NonFinite {t, what}` (`what`
//! as an index into [`NON_FINITE_WHAT`]), 3 `BarrierExceeded {t, channel, norm_e, limit}`.

use asmc_core::ControlError;

/// The signal names a `NonFinite` error can carry across the link (an unknown one travels as
/// the last, `"controller signal"`).
pub const NON_FINITE_WHAT: [&str; 8] = [
    "controller state",
    "barrier error e",
    "funnel rho(t)",
    "sliding variable s",
    "plant state",
    "actuator mode",
    "scenario",
    "controller signal",
];

/// The error as a frame payload (six values). Non-finite fields (the value of a NaN
/// measurement outside the box, say) travel as `NonFinite {t, "controller signal"}`, and a
/// non-finite time as 0: a frame carries finite values only.
pub fn encode_control_error(e: &ControlError) -> [f64; 6] {
    let p = match *e {
        ControlError::OutsideConstraint {
            t,
            component,
            value,
            lower,
            upper,
        } => [0.0, t, component as f64, value, lower, upper],
        ControlError::SingularRegressor {
            t,
            det,
            rcond,
            rcond_min,
        } => [1.0, t, det, rcond, rcond_min, 0.0],
        ControlError::NonFinite { t, what } => {
            let i = NON_FINITE_WHAT
                .iter()
                .position(|w| *w == what)
                .unwrap_or(NON_FINITE_WHAT.len() - 1);
            [2.0, t, i as f64, 0.0, 0.0, 0.0]
        }
        ControlError::BarrierExceeded {
            t,
            channel,
            norm_e,
            limit,
        } => [3.0, t, channel as f64, norm_e, limit, 0.0],
        _ => [2.0, e.time(), 7.0, 0.0, 0.0, 0.0],
    };
    if p.iter().all(|v| v.is_finite()) {
        p
    } else {
        let t = if p[1].is_finite() { p[1] } else { 0.0 };
        [2.0, t, 7.0, 0.0, 0.0, 0.0]
    }
}

/// The error a payload encodes; `None` if it is not one [`encode_control_error`] writes.
pub fn decode_control_error(p: &[f64]) -> Option<ControlError> {
    if p.len() != 6 {
        return None;
    }
    let index = |v: f64| (v >= 0.0 && v.fract() == 0.0 && v < 1e9).then_some(v as usize);
    Some(match p[0] as i64 {
        0 => ControlError::OutsideConstraint {
            t: p[1],
            component: index(p[2])?,
            value: p[3],
            lower: p[4],
            upper: p[5],
        },
        1 => ControlError::SingularRegressor {
            t: p[1],
            det: p[2],
            rcond: p[3],
            rcond_min: p[4],
        },
        2 => ControlError::NonFinite {
            t: p[1],
            what: NON_FINITE_WHAT.get(index(p[2])?)?,
        },
        3 => ControlError::BarrierExceeded {
            t: p[1],
            channel: index(p[2])?,
            norm_e: p[3],
            limit: p[4],
        },
        _ => return None,
    })
}
