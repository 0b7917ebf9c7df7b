"""Law (9) on the varying-leader scenario (the paper's Sec. V): the figure of one run, drawn
with matplotlib from the numpy trajectories that asmc returns.

    pip install ./asmc-py matplotlib
    python asmc-py/examples/law9_varying_figure.py [--seed 1] [--mu 1.0] [--out law9_varying.png]

Panels: the image-plane error x = pi - pi_d in its box (the constraint (4)-(6)), the formation
error r_ij - r_d, the commands (b_cmd, w_cmd) and the adaptive gain Kbar of (9). The numbers are
those of `cargo run --release --example formation -- --law 9 --scenario varying --seed 1`.
"""

import argparse

import asmc


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--mu", type=float, default=1.0)
    p.add_argument("--out", default="law9_varying.png")
    a = p.parse_args()

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run = asmc.run_formation("9", "varying", mu=a.mu, seed=a.seed)
    rep, tr = run["report"], run["trajectories"]
    t = tr["t"]
    # The box of the varying scenario (examples/scenarios/varying.json: camera.delta1/delta2).
    lower, upper = (-0.38, -0.47), (0.40, 0.11)

    fig, ax = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    for k, (name, colour) in enumerate([("u", "C0"), ("v", "C1")]):
        ax[0].plot(t, tr["x"][:, k], colour, label=f"x_{name}")
        ax[0].axhline(lower[k], color=colour, ls="--", lw=0.8)
        ax[0].axhline(upper[k], color=colour, ls="--", lw=0.8)
    ax[0].set_ylabel("image error")
    ax[0].legend(loc="upper right")
    ax[1].plot(t, 1000 * tr["r_err"][:, 0], label="x")
    ax[1].plot(t, 1000 * tr["r_err"][:, 1], label="y")
    ax[1].set_ylabel("r_ij - r_d (mm)")
    ax[1].legend(loc="upper right")
    ax[2].plot(t, tr["u"][:, 0], label="b_cmd (m/s)")
    ax[2].plot(t, tr["u"][:, 1], label="w_cmd (rad/s)")
    ax[2].set_ylabel("commands")
    ax[2].legend(loc="upper right")
    ax[3].plot(t, tr["gain"])
    ax[3].set_ylabel("gain Kbar")
    ax[3].set_xlabel("t (s)")
    rmse = rep["rmse_mm"]
    title = f"law (9) mu={a.mu}, varying leader, seed {a.seed}: " + (
        f"RMSE {rmse:.2f} mm, MAPE {rep['mape_pct']:.2f} %" if rmse is not None else rep["stop_detail"]
    )
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}: {title}")


if __name__ == "__main__":
    main()
