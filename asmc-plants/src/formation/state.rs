//! The formation plant's state: unicycle poses and actuator velocities (continuous), the input
//! delay line and the leader's phase (discrete). `Copy`, heap-free.

use super::kinematics::Pose;
use asmc_core::{Real, StateSpace};
use core::hint::black_box;
use nalgebra::Vector2;

/// Capacity of the input-delay line: the number of commands that can be in flight at once.
/// At the experiment's 30 Hz and 0.05 s delay at most two are; a controller faster than
/// `QUEUE_CAPACITY / delay` (640 Hz at 0.05 s) overflows it (see [`CommandQueue::overflows`]).
pub const QUEUE_CAPACITY: usize = 32;

/// A fixed-size ring buffer of commands waiting for their release time `t_apply + delay`.
///
/// Release times are kept in insertion order, which is time order for commands applied at
/// non-decreasing times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandQueue<T: Real> {
    release: [T; QUEUE_CAPACITY],
    command: [Vector2<T>; QUEUE_CAPACITY],
    head: usize,
    len: usize,
    overflows: u32,
}

impl<T: Real> Default for CommandQueue<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real> CommandQueue<T> {
    /// An empty queue.
    pub fn new() -> Self {
        Self {
            release: [T::zero(); QUEUE_CAPACITY],
            command: [Vector2::zeros(); QUEUE_CAPACITY],
            head: 0,
            len: 0,
            overflows: 0,
        }
    }

    /// Number of commands waiting.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no command is waiting.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// How many pending commands were discarded because the queue was full.
    pub fn overflows(&self) -> u32 {
        self.overflows
    }

    /// The `i`-th waiting command (0 = next to be released): `(release time, command)`.
    pub fn get(&self, i: usize) -> Option<(T, Vector2<T>)> {
        (i < self.len).then(|| {
            let k = (self.head + i) % QUEUE_CAPACITY;
            (self.release[k], self.command[k])
        })
    }

    /// Queues `command` for release at `release`. When full, the oldest pending command is
    /// discarded (it never takes effect) and the overflow counter is incremented.
    pub fn push(&mut self, release: T, command: Vector2<T>) {
        if self.len == QUEUE_CAPACITY {
            self.head = (self.head + 1) % QUEUE_CAPACITY;
            self.len -= 1;
            self.overflows = self.overflows.saturating_add(1);
        }
        let k = (self.head + self.len) % QUEUE_CAPACITY;
        self.release[k] = release;
        self.command[k] = command;
        self.len += 1;
    }

    /// Removes every command due at or before `t` and returns the last of them.
    pub fn release_due(&mut self, t: T) -> Option<Vector2<T>> {
        let mut last = None;
        while let Some((r, u)) = self.get(0) {
            if r > t {
                break;
            }
            last = Some(u);
            self.head = (self.head + 1) % QUEUE_CAPACITY;
            self.len -= 1;
        }
        last
    }

    /// The command in effect at `t` given the active one: the last queued command released
    /// strictly before `t`, else `active`. (Strict, so that a segment ending at a release time
    /// sees the old command up to its end; the plant's event then makes the new one active.)
    pub fn in_effect(&self, t: T, active: Vector2<T>) -> Vector2<T> {
        let mut u = active;
        for i in 0..self.len {
            let (r, c) = self.get(i).expect("index in range");
            if r < t {
                u = c;
            } else {
                break;
            }
        }
        u
    }

    /// The first release time strictly after `t`.
    pub fn next_release_after(&self, t: T) -> Option<T> {
        (0..self.len)
            .map(|i| self.get(i).expect("index in range").0)
            .find(|&r| r > t)
    }
}

/// The state of a [`FormationPlant`](super::FormationPlant).
///
/// Continuous (integrated): `leader`, `follower`, `velocity`. Discrete (carried unchanged by
/// integrators, changed only by [`Plant::apply_command`](asmc_core::Plant::apply_command) and
/// [`Plant::on_event`](asmc_core::Plant::on_event)): `active`, `last_command`, `queue`,
/// `leader_stepped`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FormationState<T: Real> {
    /// Leader pose `(x_i, y_i, theta_i)`.
    pub leader: Pose<T>,
    /// Follower pose `(x_j, y_j, theta_j)`.
    pub follower: Pose<T>,
    /// Output of the actuator lag: the follower's actual `[b_j, w_j]` in the lag modes
    /// (unused, and zero, in [`ActuatorMode::Gain`](super::ActuatorMode::Gain)).
    pub velocity: Vector2<T>,
    /// The command released from the delay line (entering the lag, or scaled by `beta(t)` in
    /// the gain mode).
    pub active: Vector2<T>,
    /// The most recently applied command `[b_cmd, w_cmd]`, before the delay.
    pub last_command: Vector2<T>,
    /// Commands waiting for release.
    pub queue: CommandQueue<T>,
    /// Whether the leader's velocity step has been taken.
    pub leader_stepped: bool,
}

impl<T: Real> StateSpace<T> for FormationState<T> {
    #[inline]
    fn axpy(&self, h: T, d: &Self) -> Self {
        Self {
            leader: self.leader.axpy(h, &d.leader),
            follower: self.follower.axpy(h, &d.follower),
            velocity: self.velocity + d.velocity * h,
            ..*self
        }
    }

    /// The continuous part only: the delay line (768 bytes) and the other discrete parts stay.
    #[inline]
    fn axpy_assign(&mut self, h: T, d: &Self) {
        self.leader = self.leader.axpy(h, &d.leader);
        self.follower = self.follower.axpy(h, &d.follower);
        self.velocity += d.velocity * h;
    }

    /// The continuous part only, from `base`; `self` holds `base`'s discrete part (the
    /// integrators' scratch state, cloned from `base`).
    #[inline]
    fn set_axpy(&mut self, base: &Self, h: T, d: &Self) {
        debug_assert!(
            self.queue == base.queue
                && self.active == base.active
                && self.last_command == base.last_command
                && self.leader_stepped == base.leader_stepped,
            "set_axpy on a state whose discrete part is not base's"
        );
        self.leader = base.leader.axpy(h, &d.leader);
        self.follower = base.follower.axpy(h, &d.follower);
        self.velocity = base.velocity + d.velocity * h;
    }

    fn accumulate_error(&self, err: &Self, other: &Self, atol: T, rtol: T, acc: &mut (T, usize)) {
        let parts = |s: &Self| {
            [
                s.leader.x,
                s.leader.y,
                s.leader.theta,
                s.follower.x,
                s.follower.y,
                s.follower.theta,
                s.velocity[0],
                s.velocity[1],
            ]
        };
        parts(self).accumulate_error(&parts(err), &parts(other), atol, rtol, acc);
    }

    /// Every continuous part finite, with one comparison: `v - v` is `+0` for a finite `v` and
    /// NaN for an infinite or NaN one, so the sum of the eight differences is `0` exactly when
    /// each part is finite (the output check makes this test after every step).
    #[inline]
    fn is_finite(&self) -> bool {
        // `v - v` on purpose: zero or NaN, not zero (no fast-math here).
        #[allow(clippy::eq_op)]
        let d = |v: T| v - v;
        let (l, f) = (&self.leader, &self.follower);
        // The headings read alone (`black_box`): the flow has just stored each of them apart
        // from its position pair, and a vector load pairing a heading with a neighbour waits
        // for both stores to retire (store forwarding fails): with such loads the exact-flow
        // run took ~15 % longer for fewer instructions. `black_box` is a best-effort hint
        // (std documents it for benchmarks): the result does not depend on it, only the
        // timing, and a compiler that loads differently may undo the gain.
        let (lt, ft) = (black_box(l.theta), black_box(f.theta));
        let sum = ((d(l.x) + d(l.y)) + (d(f.x) + d(f.y)))
            + ((d(lt) + d(ft)) + (d(self.velocity[0]) + d(self.velocity[1])));
        sum == T::zero()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn state(c: &[f64; 8], queued: usize, stepped: bool) -> FormationState<f64> {
        let mut queue = CommandQueue::new();
        for k in 0..queued {
            queue.push(k as f64 * 0.05 + c[0], v(c[1] + k as f64));
        }
        FormationState {
            leader: Pose {
                x: c[0],
                y: c[1],
                theta: c[2],
            },
            follower: Pose {
                x: c[3],
                y: c[4],
                theta: c[5],
            },
            velocity: Vector2::new(c[6], c[7]),
            active: v(c[7]),
            last_command: v(c[6]),
            queue,
            leader_stepped: stepped,
        }
    }

    fn bits(s: &FormationState<f64>) -> [u64; 8] {
        [
            s.leader.x,
            s.leader.y,
            s.leader.theta,
            s.follower.x,
            s.follower.y,
            s.follower.theta,
            s.velocity[0],
            s.velocity[1],
        ]
        .map(f64::to_bits)
    }

    proptest! {
        /// The in-place forms the integrators use are `axpy` bit for bit, discrete part
        /// included (a delay line of any length, either phase).
        #[test]
        fn in_place_axpy_is_axpy_bit_for_bit(
            c in prop::array::uniform8(-1e3..1e3f64),
            dc in prop::array::uniform8(-1e3..1e3f64),
            h in -1.0..1.0f64,
            queued in 0usize..5,
            stepped in any::<bool>(),
        ) {
            let y = state(&c, queued, stepped);
            let d = state(&dc, 0, false);
            let expected = y.axpy(h, &d);
            let mut set = y;
            set.set_axpy(&y, h, &d);
            prop_assert_eq!(bits(&set), bits(&expected));
            prop_assert_eq!(set, expected);
            let mut assigned = y;
            assigned.axpy_assign(h, &d);
            prop_assert_eq!(bits(&assigned), bits(&expected));
            prop_assert_eq!(assigned, expected);
            // A chain, as RK4's final combination sums it.
            let chain = y.axpy(h, &d).axpy(0.5 * h, &y).axpy(h / 3.0, &d);
            let mut acc = y;
            acc.set_axpy(&y, h, &d);
            acc.axpy_assign(0.5 * h, &y);
            acc.axpy_assign(h / 3.0, &d);
            prop_assert_eq!(bits(&acc), bits(&chain));
            prop_assert_eq!(acc, chain);
        }
    }

    fn special() -> impl Strategy<Value = f64> {
        prop_oneof![
            4 => -1e300..1e300f64,
            1 => Just(f64::NAN),
            1 => Just(f64::INFINITY),
            1 => Just(f64::NEG_INFINITY),
            1 => Just(f64::MAX),
            1 => Just(-0.0),
            1 => Just(f64::MIN_POSITIVE / 4.0),
        ]
    }

    proptest! {
        /// `is_finite` by the sum of differences is "every continuous part is finite", for any
        /// mix of finite values (the largest, subnormals, `-0`), NaN and infinities; the
        /// discrete parts (a queued command that is not finite) are not its business.
        #[test]
        fn is_finite_is_every_continuous_part_finite(
            c in prop::array::uniform8(special()),
            queued in 0usize..3,
        ) {
            let mut s = state(&c, 0, false);
            for k in 0..queued {
                s.queue.push(k as f64, Vector2::new(f64::NAN, f64::INFINITY));
            }
            prop_assert_eq!(s.is_finite(), c.iter().all(|v| v.is_finite()));
        }
    }

    fn v(a: f64) -> Vector2<f64> {
        Vector2::new(a, -a)
    }

    #[test]
    fn queue_releases_in_order_and_reports_the_next_release() {
        let mut q = CommandQueue::new();
        assert!(q.is_empty());
        q.push(1.0, v(1.0));
        q.push(2.0, v(2.0));
        q.push(3.0, v(3.0));
        assert_eq!(q.len(), 3);
        assert_eq!(q.next_release_after(0.0), Some(1.0));
        assert_eq!(q.next_release_after(1.0), Some(2.0));
        assert_eq!(q.next_release_after(3.0), None);
        // In effect: strictly after the release time.
        assert_eq!(q.in_effect(1.0, v(0.0)), v(0.0));
        assert_eq!(q.in_effect(1.5, v(0.0)), v(1.0));
        assert_eq!(q.in_effect(2.5, v(0.0)), v(2.0));
        // Release: at or before.
        assert_eq!(q.release_due(0.5), None);
        assert_eq!(q.release_due(2.0), Some(v(2.0)));
        assert_eq!(q.len(), 1);
        assert_eq!(q.get(0), Some((3.0, v(3.0))));
        assert_eq!(q.get(1), None);
        assert_eq!(q.release_due(10.0), Some(v(3.0)));
        assert!(q.is_empty());
    }

    #[test]
    fn queue_wraps_and_counts_overflows() {
        let mut q = CommandQueue::new();
        // Wrap the ring a few times with at most two in flight.
        for k in 0..100 {
            q.push(k as f64 + 0.5, v(k as f64));
            if k >= 1 {
                assert_eq!(q.release_due(k as f64), Some(v((k - 1) as f64)));
            }
        }
        assert_eq!(q.overflows(), 0);
        let mut q = CommandQueue::new();
        for k in 0..QUEUE_CAPACITY + 3 {
            q.push(k as f64, v(k as f64));
        }
        assert_eq!(q.len(), QUEUE_CAPACITY);
        assert_eq!(q.overflows(), 3);
        // The three oldest were discarded.
        assert_eq!(q.get(0), Some((3.0, v(3.0))));
        assert_eq!(
            q.get(QUEUE_CAPACITY - 1).unwrap().0,
            (QUEUE_CAPACITY + 2) as f64
        );
    }
}
