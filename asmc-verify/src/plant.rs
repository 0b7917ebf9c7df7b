//! Random plants of the form (1), built from parameters that satisfy the paper's assumptions by
//! construction.
//!
//! Every object here is a pure function of a serde-serializable parameter value: a plant is
//! rebuilt exactly from its parameters, so a counterexample is replayed from its JSON, and a
//! shrunk parameter value is still an admissible plant (the assumptions are properties of the
//! construction, not of the numbers).

use crate::memo::{memoised, Key, Memo};
use asmc_core::{Model, OutputLost, Plant};
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};
use std::cell::RefCell;

/// The constraint box `delta1 < x < delta2` with `delta1 < 0 < delta2`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BoxParams<const N: usize> {
    /// Lower corner (every component `< 0`).
    pub delta1: SVector<f64, N>,
    /// Upper corner (every component `> 0`).
    pub delta2: SVector<f64, N>,
}

impl<const N: usize> BoxParams<N> {
    /// `Lambda = diag(delta2 - delta1)` as a vector.
    pub fn lambda(&self) -> SVector<f64, N> {
        self.delta2 - self.delta1
    }
    /// `||Lambda^{-1}|| = 1 / min_k (delta2_k - delta1_k)` (induced 2-norm of a diagonal).
    pub fn lambda_inv_norm(&self) -> f64 {
        1.0 / self.lambda().min()
    }
    /// The state with "signed fractions" `s_k in (-1, 1)`: `s_k |delta1_k|` for `s_k < 0`,
    /// `s_k delta2_k` otherwise. `s = 0` is the origin; `|s_k| < 1` is strictly inside.
    pub fn point(&self, s: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::from_fn(|k, _| {
            if s[k] < 0.0 {
                -s[k] * self.delta1[k]
            } else {
                s[k] * self.delta2[k]
            }
        })
    }
    /// Whether `x` is strictly inside (the open box `delta1 < x < delta2`, exact comparisons;
    /// `false` for NaN).
    pub fn contains_strictly(&self, x: &SVector<f64, N>) -> bool {
        (0..N).all(|k| x[k] > self.delta1[k] && x[k] < self.delta2[k])
    }
    /// The smallest distance to a wall, relative to the box's width, per component: `> 0`
    /// exactly when `x` is strictly inside ([`BoxParams::contains_strictly`]; a point inside
    /// whose relative distance rounds to zero gets the smallest positive float), `<= 0` on a
    /// wall or outside, NaN for a NaN component.
    pub fn margin(&self, x: &SVector<f64, N>) -> f64 {
        let m = (0..N)
            .map(|k| (x[k] - self.delta1[k]).min(self.delta2[k] - x[k]) / self.lambda()[k])
            .fold(f64::INFINITY, f64::min);
        if x.iter().any(|v| v.is_nan()) {
            f64::NAN
        } else if self.contains_strictly(x) {
            m.max(f64::from_bits(1))
        } else {
            m.min(0.0)
        }
    }
}

/// One term `amp_i sin(freq t + phase_i + coupling x_i)` of a perturbation, per component `i`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sinusoid<const N: usize> {
    /// Amplitudes (any sign; the sum is normalised).
    pub amp: SVector<f64, N>,
    /// Angular frequency (rad/s, `>= 0`; `0` with `phase = pi/2` is a constant bias).
    pub freq: f64,
    /// Phases.
    pub phase: SVector<f64, N>,
    /// State coupling: the term depends on `x_i` through `coupling x_i`.
    pub coupling: f64,
}

/// A perturbation `alpha(x, t)` satisfying Assumption 1 with the stated `alpha_bar`:
///
/// `alpha(x,t) = alpha_bar level(t) h(x) r(x,t) / R`, `r_i = sum_k amp_ki sin(freq_k t + phase_ki + coupling_k x_i)`,
///
/// with `R = sqrt(sum_i (sum_k |amp_ki|)^2) >= ||r||`, `h = max(alpha0(x), 1)`, and
/// `level(t) = level_before` for `t < step_time`, `level_after` after (an abrupt change like the
/// paper's leader step at 39 s), both in `[0, 1]`. Hence `||alpha|| <= h(x) alpha_bar` always.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PerturbationParams<const N: usize> {
    /// The bound `alpha_bar > 0` of Assumption 1 (known to the certificate, not the controller).
    pub alpha_bar: f64,
    /// The fraction of the bound used before the step, in `[0, 1]`.
    pub level_before: f64,
    /// The fraction of the bound used after the step, in `[0, 1]`.
    pub level_after: f64,
    /// Time of the abrupt change.
    pub step_time: f64,
    /// Three smooth terms.
    pub terms: [Sinusoid<N>; 3],
}

impl<const N: usize> PerturbationParams<N> {
    /// No perturbation (with bound `alpha_bar`).
    pub fn zero(alpha_bar: f64) -> Self {
        let t = Sinusoid {
            amp: SVector::zeros(),
            freq: 0.0,
            phase: SVector::zeros(),
            coupling: 0.0,
        };
        Self {
            alpha_bar,
            level_before: 0.0,
            level_after: 0.0,
            step_time: 0.0,
            terms: [t; 3],
        }
    }

    fn normaliser(&self) -> f64 {
        let mut s = 0.0;
        for i in 0..N {
            let a: f64 = self.terms.iter().map(|t| t.amp[i].abs()).sum();
            s += a * a;
        }
        s.sqrt()
    }

    /// `alpha(x, t)` given `h(x)`.
    #[inline]
    pub fn eval(&self, x: &SVector<f64, N>, t: f64, h: f64) -> SVector<f64, N> {
        let r_norm = self.normaliser();
        if r_norm == 0.0 {
            return SVector::zeros();
        }
        let level = if t < self.step_time {
            self.level_before
        } else {
            self.level_after
        };
        let r = SVector::<f64, N>::from_fn(|i, _| {
            self.terms
                .iter()
                .map(|k| k.amp[i] * (k.freq * t + k.phase[i] + k.coupling * x[i]).sin())
                .sum()
        });
        r * (self.alpha_bar * level.clamp(0.0, 1.0) * h / r_norm)
    }
}

/// The uncertain input gain `beta(x,t) = beta_lo + (beta_hi - beta_lo)(1 + sin(freq t + phase + coupling x_0))/2`,
/// in `[beta_lo, beta_hi]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InputGainParams {
    /// Known lower bound `beta_lo > 0`.
    pub beta_lo: f64,
    /// Upper bound `beta_hi >= beta_lo` (unknown to the controller).
    pub beta_hi: f64,
    /// Angular frequency.
    pub freq: f64,
    /// Phase.
    pub phase: f64,
    /// State coupling.
    pub coupling: f64,
}

impl InputGainParams {
    /// `beta(x, t)`.
    #[inline]
    pub fn eval<const N: usize>(&self, x: &SVector<f64, N>, t: f64) -> f64 {
        let x0 = if N > 0 { x[0] } else { 0.0 };
        let s = 0.5 * (1.0 + (self.freq * t + self.phase + self.coupling * x0).sin());
        self.beta_lo + (self.beta_hi - self.beta_lo) * s
    }
}

/// The known regressor `Phi(x) = diag(scale) (I + (r/N) A(x))`, `A_ij = sin(coupling_ij x_j + phase_ij)`.
///
/// `||(r/N) A||_2 <= r < 1`, so `Phi` is invertible with condition number at most
/// [`RegressorParams::condition_bound`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RegressorParams<const N: usize> {
    /// Diagonal scale (every component `> 0`).
    pub scale: SVector<f64, N>,
    /// Coupling strength `0 <= r < 1`.
    pub r: f64,
    /// Couplings.
    pub coupling: SMatrix<f64, N, N>,
    /// Phases.
    pub phase: SMatrix<f64, N, N>,
}

impl<const N: usize> RegressorParams<N> {
    /// The identity regressor.
    pub fn identity() -> Self {
        Self {
            scale: SVector::repeat(1.0),
            r: 0.0,
            coupling: SMatrix::zeros(),
            phase: SMatrix::zeros(),
        }
    }
    /// `Phi(x)`.
    ///
    /// Memoised per thread on the exact bits of `x` and of these parameters: the plant's
    /// vector field and the controller's known model evaluate the same `Phi` at the same `x`
    /// at every integrator stage, and a hit returns exactly what
    /// [`RegressorParams::eval_uncached`] would (a model never gets a `Phi` computed from
    /// other parameters than its own).
    #[inline]
    pub fn eval(&self, x: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        memoised(
            &PHI_MEMO,
            &PhiKey { p: self, x },
            N * N,
            || self.eval_uncached(x),
            |phi, out| out.copy_from_slice(phi.as_slice()),
            SMatrix::from_column_slice,
        )
    }
    /// `Phi(x)`, always computed.
    #[inline]
    pub fn eval_uncached(&self, x: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let k = self.r / N as f64;
        let m = SMatrix::<f64, N, N>::from_fn(|i, j| {
            let a = (self.coupling[(i, j)] * x[j] + self.phase[(i, j)]).sin();
            if i == j {
                1.0 + k * a
            } else {
                k * a
            }
        });
        SMatrix::from_diagonal(&self.scale) * m
    }
    /// An upper bound of the 2-norm condition number: `(max scale/min scale)(1 + r)/(1 - r)`.
    pub fn condition_bound(&self) -> f64 {
        self.scale.max() / self.scale.min() * (1.0 + self.r) / (1.0 - self.r)
    }
}

thread_local! {
    static PHI_MEMO: RefCell<Memo> = const { RefCell::new(Memo::EMPTY) };
    static FORCING_MEMO: RefCell<Memo> = const { RefCell::new(Memo::EMPTY) };
}

/// The key of [`RegressorParams::eval`]: `x`, then every parameter.
struct PhiKey<'a, const N: usize> {
    p: &'a RegressorParams<N>,
    x: &'a SVector<f64, N>,
}

impl<const N: usize> Key for PhiKey<'_, N> {
    const LEN: usize = 2 * N * N + 2 * N + 1;
    #[inline(always)]
    fn lead(&self, f: &mut impl FnMut(f64)) {
        self.x.iter().for_each(|&v| f(v));
    }
    #[inline(always)]
    fn rest(&self, f: &mut impl FnMut(f64)) {
        let p = self.p;
        p.scale.iter().for_each(|&v| f(v));
        f(p.r);
        p.coupling.iter().for_each(|&v| f(v));
        p.phase.iter().for_each(|&v| f(v));
    }
}

/// The key of the plant's forcing (`alpha(x, t)` and `beta(x, t)`): `t`, `x`, then every
/// parameter they depend on.
struct ForcingKey<'a, const N: usize> {
    p: &'a PlantParams<N>,
    t: f64,
    x: &'a SVector<f64, N>,
}

impl<const N: usize> Key for ForcingKey<'_, N> {
    const LEN: usize = N + 1 + 1 + 4 + 3 * (2 * N + 2) + 5;
    #[inline(always)]
    fn lead(&self, f: &mut impl FnMut(f64)) {
        f(self.t);
        self.x.iter().for_each(|&v| f(v));
    }
    #[inline(always)]
    fn rest(&self, f: &mut impl FnMut(f64)) {
        let p = self.p;
        f(p.alpha0_gain);
        let a = &p.perturbation;
        f(a.alpha_bar);
        f(a.level_before);
        f(a.level_after);
        f(a.step_time);
        for k in &a.terms {
            k.amp.iter().for_each(|&v| f(v));
            f(k.freq);
            k.phase.iter().for_each(|&v| f(v));
            f(k.coupling);
        }
        let b = &p.input_gain;
        f(b.beta_lo);
        f(b.beta_hi);
        f(b.freq);
        f(b.phase);
        f(b.coupling);
    }
}

/// Everything that defines a random plant (1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlantParams<const N: usize> {
    /// The known shape `alpha0(x) = alpha0_gain ||x||` of Assumption 1.
    pub alpha0_gain: f64,
    /// The perturbation.
    pub perturbation: PerturbationParams<N>,
    /// The input gain.
    pub input_gain: InputGainParams,
    /// The regressor.
    pub regressor: RegressorParams<N>,
}

impl<const N: usize> PlantParams<N> {
    /// `alpha0(x)`.
    #[inline]
    pub fn alpha0(&self, x: &SVector<f64, N>) -> f64 {
        self.alpha0_gain * x.norm()
    }
    /// What a controller may know: `Phi`, `alpha0`, `beta_lo`.
    pub fn model(&self) -> KnownModel<N> {
        KnownModel {
            alpha0_gain: self.alpha0_gain,
            beta_lo: self.input_gain.beta_lo,
            regressor: self.regressor,
        }
    }
    /// The plant.
    pub fn plant(&self) -> RandomPlant<N> {
        RandomPlant { params: *self }
    }
    /// The constants of Assumption 1 and the input-gain bounds, as a certificate needs them.
    pub fn assumptions(&self) -> Assumptions {
        Assumptions {
            alpha_bar: self.perturbation.alpha_bar,
            beta_lo: self.input_gain.beta_lo,
            beta_hi: self.input_gain.beta_hi,
        }
    }
}

/// The constants of the paper's assumptions: `alpha_bar` (Assumption 1) and `beta_lo <= beta <= beta_hi`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Assumptions {
    /// Perturbation bound of Assumption 1.
    pub alpha_bar: f64,
    /// Known lower bound of the input gain.
    pub beta_lo: f64,
    /// Upper bound of the input gain.
    pub beta_hi: f64,
}

impl Assumptions {
    /// `q* = alpha* + beta_hi/beta_lo - 1` (paper note 3) with `alpha* = ||Lambda^{-1}|| alpha_bar`.
    pub fn q_star(&self, lambda_inv_norm: f64) -> f64 {
        lambda_inv_norm * self.alpha_bar + self.beta_hi / self.beta_lo - 1.0
    }
}

/// The controller's knowledge of a [`RandomPlant`]: `Phi(x)`, `alpha0(x)`, `beta_lo`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KnownModel<const N: usize> {
    /// `alpha0(x) = alpha0_gain ||x||`.
    pub alpha0_gain: f64,
    /// `beta_lo`.
    pub beta_lo: f64,
    /// `Phi(x)`.
    pub regressor: RegressorParams<N>,
}

impl<const N: usize> Model<f64, N> for KnownModel<N> {
    #[inline]
    fn regressor(&self, x: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.regressor.eval(x)
    }
    #[inline]
    fn alpha0(&self, x: &SVector<f64, N>) -> f64 {
        self.alpha0_gain * x.norm()
    }
    #[inline]
    fn beta_lo(&self) -> f64 {
        self.beta_lo
    }
}

/// The random plant `xdot = alpha(x,t) + beta(x,t) Phi(x) u` (1) with a memoryless input.
/// Its state is `(x, u)`: the latched command is part of the state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RandomPlant<const N: usize> {
    /// The parameters.
    pub params: PlantParams<N>,
}

impl<const N: usize> RandomPlant<N> {
    /// `xdot` at `(t, x)` under command `u`: the closed-loop vector field a certificate's
    /// derivative is evaluated on.
    #[inline]
    pub fn velocity(&self, t: f64, x: &SVector<f64, N>, u: &SVector<f64, N>) -> SVector<f64, N> {
        let (alpha, beta) = self.forcing(t, x);
        alpha + self.params.regressor.eval(x) * u * beta
    }
    /// `(alpha(x, t), beta(x, t))`, memoised per thread on the bits of `t`, `x` and every
    /// parameter: the checker's exact `xdot` at a record instant and the next segment's first
    /// integrator stage repeat the last stage's point.
    #[inline]
    fn forcing(&self, t: f64, x: &SVector<f64, N>) -> (SVector<f64, N>, f64) {
        let p = &self.params;
        memoised(
            &FORCING_MEMO,
            &ForcingKey { p, t, x },
            N + 1,
            || {
                let h = p.alpha0(x).max(1.0);
                (p.perturbation.eval(x, t, h), p.input_gain.eval(x, t))
            },
            |(a, b), out| {
                out[..N].copy_from_slice(a.as_slice());
                out[N] = *b;
            },
            |v| (SVector::from_column_slice(&v[..N]), v[N]),
        )
    }
    /// The initial plant state at `x0` (zero command).
    pub fn state(&self, x0: SVector<f64, N>) -> (SVector<f64, N>, SVector<f64, N>) {
        (x0, SVector::zeros())
    }
}

impl<const N: usize> Plant<f64, N> for RandomPlant<N> {
    type State = (SVector<f64, N>, SVector<f64, N>);
    #[inline]
    fn derivative(&self, t: f64, s: &Self::State) -> Self::State {
        (self.velocity(t, &s.0, &s.1), SVector::zeros())
    }
    #[inline]
    fn apply_command(&self, _t: f64, s: &Self::State, u: &SVector<f64, N>) -> Self::State {
        (s.0, *u)
    }
    #[inline]
    fn output(&self, _t: f64, s: &Self::State) -> Result<SVector<f64, N>, OutputLost> {
        Ok(s.0)
    }
}

/// A plant whose controlled output's time derivative is available exactly: what a certificate
/// needs to evaluate `Vdot` from the closed-loop vector field rather than by differencing.
pub trait OutputRate<const N: usize>: Plant<f64, N> {
    /// `d/dt output(t, state)` at a state whose latched command is the one in effect.
    fn output_rate(&self, t: f64, state: &Self::State) -> SVector<f64, N>;
}

impl<const N: usize> OutputRate<N> for RandomPlant<N> {
    #[inline]
    fn output_rate(&self, t: f64, s: &Self::State) -> SVector<f64, N> {
        self.velocity(t, &s.0, &s.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector2};

    fn regressor(shift: f64) -> RegressorParams<2> {
        RegressorParams {
            scale: Vector2::new(1.3, 0.8),
            r: 0.4,
            coupling: Matrix2::new(1.1, 0.7, 0.3, 1.9),
            phase: Matrix2::new(0.2 + shift, 4.5, 4.1, 0.1),
        }
    }

    /// The memo returns exactly the computed value, for the caller's own parameters only.
    #[test]
    fn memoised_phi_is_exact_and_keyed_on_the_parameters() {
        let (a, b) = (regressor(0.0), regressor(1e-15));
        let x = Vector2::new(0.3, -0.2);
        let pa = a.eval(&x);
        assert_eq!(pa, a.eval_uncached(&x));
        // Same x, other parameters (a model that is not the truth): its own Phi, not a's.
        let pb = b.eval(&x);
        assert_eq!(pb, b.eval_uncached(&x));
        assert_ne!(pa, pb);
        assert_eq!(a.eval(&x), pa);
        // -0.0 and 0.0 are different keys.
        let z = a.eval(&Vector2::new(0.0, 0.0));
        assert_eq!(z, a.eval_uncached(&Vector2::new(0.0, 0.0)));
        assert_eq!(
            a.eval(&Vector2::new(-0.0, 0.0)).map(f64::to_bits),
            a.eval_uncached(&Vector2::new(-0.0, 0.0)).map(f64::to_bits)
        );
    }

    #[test]
    fn memoised_velocity_is_exact() {
        let p = PlantParams {
            alpha0_gain: 1.5,
            perturbation: PerturbationParams {
                alpha_bar: 0.4,
                level_before: 0.5,
                level_after: 1.0,
                step_time: 1.0,
                terms: [Sinusoid {
                    amp: Vector2::new(0.3, -0.7),
                    freq: 1.3,
                    phase: Vector2::new(0.1, 2.0),
                    coupling: 0.9,
                }; 3],
            },
            input_gain: InputGainParams {
                beta_lo: 0.5,
                beta_hi: 1.2,
                freq: 0.7,
                phase: 0.3,
                coupling: 1.1,
            },
            regressor: regressor(0.0),
        };
        let mut q = p;
        q.input_gain.beta_hi = 1.3;
        let (x, u) = (Vector2::new(0.2, -0.1), Vector2::new(1.0, 2.0));
        let direct = |p: &PlantParams<2>, t: f64| {
            let h = p.alpha0(&x).max(1.0);
            p.perturbation.eval(&x, t, h)
                + p.regressor.eval_uncached(&x) * u * p.input_gain.eval(&x, t)
        };
        for t in [0.5, 0.5, 1.0] {
            assert_eq!(p.plant().velocity(t, &x, &u), direct(&p, t));
            assert_eq!(q.plant().velocity(t, &x, &u), direct(&q, t));
        }
        assert_ne!(direct(&p, 1.0), direct(&q, 1.0));
    }
}
