//! A controller error on the wire: [`ControlError`] as the payload of a
//! [`Kind::ControllerError`](crate::Kind::ControllerError) frame, so that a run across the link
//! stops with the same error as the run in one process.
//!
//! Payload: `[code, t, a, b, c, d]` with code 0 `OutsideConstraint {t, component, value, lower,
//! upper}`, 1 `SingularRegressor {t, det, rcond, rcond_min}`, 2 `NonFinite {t, what}` (`what`
//! as an index into [`NON_FINITE_WHAT`]), 3 `BarrierExceeded {t, channel, norm_e, limit}`,
//! 4 `GainLaw {t, value, limit}` (the law's name and condition are a user's texts, which a
//! frame cannot carry: they arrive as [`GAIN_LAW_UNNAMED`]), 5 `StepRefused {t, dt, rule}` and
//! 6 `InadmissibleState {t, what, value, rule}` (`what` and `rule` as indices into
//! [`INADMISSIBLE_WHAT`], [`INADMISSIBLE_RULE`] and [`STEP_RULE`]; a text the tables do not
//! hold travels as their last entry).

use asmc_core::ControlError;

/// The signal names a `NonFinite` error can carry across the link: every name asmc-core,
/// asmc-constraints and asmc-plants use. An unknown one travels as [`NON_FINITE_FALLBACK`],
/// `"controller signal"` (index 7; the first eight entries are version 1's and keep their
/// indices).
pub const NON_FINITE_WHAT: [&str; 17] = [
    "controller state",
    "barrier error e",
    "funnel rho(t)",
    "sliding variable s",
    "plant state",
    "actuator mode",
    "scenario",
    "controller signal",
    "measurement x",
    "control u",
    "controller state derivative",
    "model alpha0(x)",
    "gain K",
    "external known drift",
    "model known drift a_k(x,t)",
    "cascade reference r",
    "cascade reference rate r_dot",
];

/// The index in [`NON_FINITE_WHAT`] of the name an unknown `NonFinite` signal travels as.
pub const NON_FINITE_FALLBACK: usize = 7;

/// The states and gains an `InadmissibleState` error can name across the link (asmc-core's
/// adaptive gains; an unknown one travels as the last, `"controller state"`).
pub const INADMISSIBLE_WHAT: [&str; 6] = [
    "adaptive gain Kbar",
    "adaptive gain Khat",
    "adaptive gain gamma_a",
    "gain K",
    "adaptive gain Kbar_k",
    "controller state",
];

/// The rules an `InadmissibleState` error can carry (an unknown one travels as the last).
pub const INADMISSIBLE_RULE: [&str; 2] = [">= 0", "in the law's admissible set"];

/// The rules a `StepRefused` error can carry: asmc-core's two (a non-positive or non-finite
/// `dt`, and a step longer than the controller's `check_step` allows); an unknown one travels
/// as the last.
pub const STEP_RULE: [&str; 4] = [
    "finite and > 0",
    "short enough that a forward-Euler step keeps the adaptive states \
     admissible (see the controller's check_step, which names the bound)",
    "finite, > 0 and short enough that a forward-Euler step keeps the \
     adaptive states admissible (see the controller's check_step)",
    "what the controller's step allows",
];

/// The law and condition a `GainLaw` error arrives with: a user's law names itself and its
/// condition with texts of its own, which a frame of numbers cannot carry (its value and limit
/// do travel).
pub const GAIN_LAW_UNNAMED: (&str, &str) =
    ("(a gain law)", "(its condition, not carried by the link)");

/// `text`'s index in `table`, or the table's last index (its fallback entry).
fn index_of(table: &[&str], text: &str) -> f64 {
    table
        .iter()
        .position(|w| *w == text)
        .unwrap_or(table.len() - 1) as f64
}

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
                .unwrap_or(NON_FINITE_FALLBACK);
            [2.0, t, i as f64, 0.0, 0.0, 0.0]
        }
        ControlError::BarrierExceeded {
            t,
            channel,
            norm_e,
            limit,
        } => [3.0, t, channel as f64, norm_e, limit, 0.0],
        ControlError::GainLaw {
            t, value, limit, ..
        } => [4.0, t, value, limit, 0.0, 0.0],
        ControlError::StepRefused { t, dt, rule } => {
            [5.0, t, dt, index_of(&STEP_RULE, rule), 0.0, 0.0]
        }
        ControlError::InadmissibleState {
            t,
            what,
            value,
            rule,
        } => [
            6.0,
            t,
            index_of(&INADMISSIBLE_WHAT, what),
            value,
            index_of(&INADMISSIBLE_RULE, rule),
            0.0,
        ],
        // A variant a later asmc-core adds: the time and the fact of an error still travel.
        _ => [2.0, e.time(), NON_FINITE_FALLBACK as f64, 0.0, 0.0, 0.0],
    };
    if p.iter().all(|v| v.is_finite()) {
        p
    } else {
        let t = if p[1].is_finite() { p[1] } else { 0.0 };
        [2.0, t, NON_FINITE_FALLBACK as f64, 0.0, 0.0, 0.0]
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
        4 => ControlError::GainLaw {
            t: p[1],
            law: GAIN_LAW_UNNAMED.0,
            condition: GAIN_LAW_UNNAMED.1,
            value: p[2],
            limit: p[3],
        },
        5 => ControlError::StepRefused {
            t: p[1],
            dt: p[2],
            rule: STEP_RULE.get(index(p[3])?)?,
        },
        6 => ControlError::InadmissibleState {
            t: p[1],
            what: INADMISSIBLE_WHAT.get(index(p[2])?)?,
            value: p[3],
            rule: INADMISSIBLE_RULE.get(index(p[4])?)?,
        },
        _ => return None,
    })
}
