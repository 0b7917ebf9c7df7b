//! Per-thread, one-entry memos of the random plant's pure functions (now `Phi(x)` only).
//!
//! A continuous-time run evaluates the same pure function at the same arguments more than
//! once: within one integrator stage the controller's known model evaluates `Phi(x)` at the
//! measured output and the plant's vector field evaluates it again at the same state. Each
//! memo holds the last argument and result of one function, keyed on the **bits** of every
//! argument *and of every parameter*, so a hit returns exactly what the computation would (the
//! memo is invisible in the results), and a caller only ever gets the value for its own
//! parameters: the model never receives anything computed from the plant's truth (a plant
//! whose true `Phi` differs from the model's simply misses). The perturbation and input gain
//! are not memoised: they are evaluated once per stage, and their memo's key (31 floats)
//! cost more than its hits saved (`RandomPlant::forcing`).

use std::cell::RefCell;
use std::thread::LocalKey;

/// Capacity of a memo, in floats (key and value). A function whose key and value do not fit
/// (large `N`) is not memoised.
const CAP: usize = 128;

/// One stored argument and result.
#[derive(Debug)]
pub(crate) struct Memo {
    /// Key length (0: empty).
    key_len: usize,
    /// Key (lead, then rest) followed by the value.
    buf: [f64; CAP],
}

impl Memo {
    /// An empty memo (for `thread_local!`).
    pub(crate) const EMPTY: Self = Self {
        key_len: 0,
        buf: [0.0; CAP],
    };
}

/// A memo key: floats compared bit for bit.
pub(crate) trait Key {
    /// Number of floats `lead` and `rest` visit together.
    const LEN: usize;
    /// The arguments that change from call to call (compared first: a miss is rejected here).
    fn lead(&self, f: &mut impl FnMut(f64));
    /// The parameters.
    fn rest(&self, f: &mut impl FnMut(f64));
}

#[inline(always)]
fn write<K: Key>(buf: &mut [f64; CAP], k: &K) {
    let mut at = 0;
    let mut put = |v: f64| {
        buf[at] = v;
        at += 1;
    };
    k.lead(&mut put);
    k.rest(&mut put);
    debug_assert_eq!(at, K::LEN, "a memo key visits exactly LEN floats");
}

#[inline(always)]
fn matches<K: Key>(buf: &[f64; CAP], k: &K) -> bool {
    let mut same = true;
    let mut at = 0;
    k.lead(&mut |v: f64| {
        same &= buf[at].to_bits() == v.to_bits();
        at += 1;
    });
    if !same {
        return false;
    }
    k.rest(&mut |v: f64| {
        same &= buf[at].to_bits() == v.to_bits();
        at += 1;
    });
    same
}

/// `compute()`, or the stored result when `key` matches the stored key bit for bit. The value
/// is stored as `val_len` floats through `encode` and rebuilt by `decode` (which must be its
/// exact inverse).
#[inline(always)]
pub(crate) fn memoised<K: Key, R>(
    memo: &'static LocalKey<RefCell<Memo>>,
    key: &K,
    val_len: usize,
    compute: impl FnOnce() -> R,
    encode: impl FnOnce(&R, &mut [f64]),
    decode: impl FnOnce(&[f64]) -> R,
) -> R {
    if K::LEN + val_len > CAP {
        return compute();
    }
    let mut compute = Some(compute);
    let r = memo.try_with(|m| {
        // Re-entered (cannot happen for these pure functions): compute, do not memoise.
        let Ok(mut m) = m.try_borrow_mut() else {
            return (compute.take().unwrap())();
        };
        let m = &mut *m;
        if m.key_len == K::LEN && matches(&m.buf, key) {
            return decode(&m.buf[K::LEN..K::LEN + val_len]);
        }
        let r = (compute.take().unwrap())();
        write(&mut m.buf, key);
        encode(&r, &mut m.buf[K::LEN..K::LEN + val_len]);
        m.key_len = K::LEN;
        r
    });
    match r {
        Ok(r) => r,
        // Thread-local storage already destroyed (thread exit).
        Err(_) => (compute.take().unwrap())(),
    }
}
