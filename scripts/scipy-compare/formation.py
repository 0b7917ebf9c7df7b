"""The formation run of asmc in Python with scipy's solve_ivp, for a side-by-side comparison.

One 120 s run of law (9) (logistic box, PI surface with mu = 1, leakage gain, saturation; the
paper's gains), constant leader, `gain` actuator (no lag, no delay: the follower's velocities
are beta(t) times the command), measurement noise on; the same model, sensor and metrics as
asmc's `asmc run --law 9 --scenario constant --actuator gain` (asmc-plants/src/formation/*,
asmc-core/src/controller, examples/src/run.rs). The noise is asmc's own sequence, read from a
file written by `cargo run --release --example noise_sequence SEED K`, so that both runs see
the same measurements. Between samples the plant is integrated by solve_ivp (RK45) with
rtol 1e-6 (and atol 1e-6, scipy's default), one call per hold interval.

    python formation.py NOISE_FILE [--repeat R]

prints one JSON line: the Table 1 metrics of the run and the best wall time of R runs (s),
timed in this process (start-up and the noise file's reading not included).
"""

import argparse
import json
import math
import time

import numpy as np
from scipy.integrate import solve_ivp

# Camera and box (CameraParams::paper): z_i, pi_d, delta1 < x < delta2.
Z_I = 0.25
PI_D = np.array([-0.016, 0.17])
DELTA1 = np.array([-0.38, -0.47])
DELTA2 = np.array([0.40, 0.11])
LAMBDA = DELTA2 - DELTA1
ZETA0 = np.log(-DELTA1) - np.log(DELTA2)
# Leader (Scenario::Constant) and actuator gain beta(t) = 0.75 + 0.25 sin(0.3 t).
B_I, W_I = 0.1, 0.07
BETA_MEAN, BETA_AMP, BETA_OMEGA = 0.75, 0.25, 0.3
# Law (9) with LeakageLawParams::paper() and the model's beta_lo = 0.5.
OMEGA, GAMMA, ETA, RHO, EPS, KBAR0, BETA_LO = 0.2, 0.0005, 0.025, 500.0, 0.1, 0.01, 0.5
# The run (RunSpec::paper).
T_END, FS, WINDOW = 120.0, 30.0, 20.0
# The desired relative position r_d = (z_i / v_d, u_d z_i / v_d).
X_D = Z_I / PI_D[1]
R_D = np.array([X_D, PI_D[0] * X_D])


def plant_rate(t, y, u):
    """Two unicycles: leader (b_i, w_i), follower beta(t) * u; y = leader pose, follower pose."""
    beta = BETA_MEAN + BETA_AMP * math.sin(BETA_OMEGA * t)
    b_j, w_j = beta * u[0], beta * u[1]
    return [
        B_I * math.cos(y[2]), B_I * math.sin(y[2]), W_I,
        b_j * math.cos(y[5]), b_j * math.sin(y[5]), w_j,
    ]


def relative_position(y):
    """r_ij of (28): the leader's position in the follower's frame."""
    s, c = math.sin(y[5]), math.cos(y[5])
    dx, dy = y[0] - y[3], y[1] - y[4]
    return np.array([c * dx + s * dy, -s * dx + c * dy])


def output(y):
    """x = pi - pi_d with pi = [y_ij / x_ij, z_i / x_ij]; None when lost (behind, outside the box)."""
    r = relative_position(y)
    if not r[0] > 0.0:
        return None
    x = np.array([r[1] / r[0], Z_I / r[0]]) - PI_D
    if not (np.all(x > DELTA1) and np.all(x < DELTA2)):
        return None
    return x


def control(x, integral, kbar):
    """Law (9): the command and the controller state's derivative (surface integral, Kbar)."""
    lo, hi = x - DELTA1, DELTA2 - x
    if not (np.all(lo > 0.0) and np.all(hi > 0.0)):
        raise ValueError("measurement outside the box")
    zeta = np.log(lo / hi)  # (5)
    chi = zeta - ZETA0
    sigma = chi + OMEGA * integral  # (7), mu = 1
    drift = OMEGA * chi
    ez = np.exp(-np.abs(zeta))
    d2 = (1.0 + ez) ** 2
    jac = LAMBDA * ez / d2  # (6): dx/dzeta = Lambda psi (1 - psi)
    g = d2 / ez  # g = (psi (1 - psi))^-1
    f_norm = math.sqrt(g @ g + drift @ drift)
    u_, v_ = x + PI_D
    h = max(abs(v_) * math.sqrt(1.0 + u_ * u_ + v_ * v_), 1.0)  # max(alpha0, 1)
    e = sigma  # zero reference
    gain = kbar * h * f_norm
    ne = math.sqrt(e @ e)
    switch = e / EPS if ne < EPS else e / ne  # (10)
    v = -GAMMA * e - gain * switch - drift
    phi = np.array([[u_ * v_ / Z_I, -(1.0 + u_ * u_)], [v_ * v_ / Z_I, -u_ * v_]])  # (30)
    u = np.linalg.solve(phi, jac * v) / BETA_LO
    kbar_rate = ETA * h * ne * f_norm - RHO * ETA * kbar
    return u, chi, kbar_rate


def simulate(noise):
    """One run; returns (metrics or None, the time the run stopped or None)."""
    dt = 1.0 / FS
    samples = int(round(T_END * FS))
    # Leader at the origin heading +x; follower at r_ij = (1.2, 0.2), theta_ij = 0.
    y = np.array([0.0, 0.0, 0.0, -1.2, -0.2, 0.0])
    integral, kbar = np.zeros(2), KBAR0
    r_err = []
    commands = []
    for k in range(samples + 1):
        t = k * dt
        x = output(y)
        if x is None:
            return None, t
        u, chi, kbar_rate = control(x + noise[k], integral, kbar)
        integral, kbar = integral + dt * chi, kbar + dt * kbar_rate
        if t >= T_END - WINDOW - 1e-9:
            r_err.append(relative_position(y) - R_D)
            commands.append(u)
        if k == samples:
            break
        sol = solve_ivp(plant_rate, (t, (k + 1) * dt), y, method="RK45", rtol=1e-6, args=(u,))
        y = sol.y[:, -1]
    r_err, commands = np.array(r_err), np.array(commands)
    sq = np.sum(r_err**2, axis=1)
    metrics = {
        "rmse_mm": 1000.0 * math.sqrt(np.mean(sq)),
        "mape_pct": 100.0 * np.mean(np.sqrt(sq)) / math.hypot(*R_D),
        "effort_b": math.sqrt(np.sum(commands[:, 0] ** 2)),
        "effort_w": math.sqrt(np.sum(commands[:, 1] ** 2)),
        "samples": len(sq),
    }
    return metrics, None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("noise_file")
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    noise = np.loadtxt(a.noise_file).reshape(-1, 2)
    best = math.inf
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        metrics, lost_at = simulate(noise)
        best = min(best, time.perf_counter() - t0)
    print(json.dumps({"metrics": metrics, "feature_lost_at": lost_at, "best_s": best}))


if __name__ == "__main__":
    main()
