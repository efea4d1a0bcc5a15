#!/usr/bin/env python3
"""Figures of `earol bench paper` (Debian's python3-matplotlib): paper_report.py DIR

Reads DIR/results.json and the runs under DIR/runs, writes DIR/figures/*.png:
  fig3_maps.png             top-down maps of tilted-EAROL and upright-baseline (paper Fig. 3(d)/(e))
  fig4_outdoor.png          outdoor trajectory over the map (Fig. 4(f))
  fig5_entropy.png          global entropy over task steps, perception-aware vs differential (Fig. 5)
  fig5_entropy_images.png   2-D entropy images at six steps, both yaw modes (Fig. 5)
  fig6_tracking_error.png   angle of the target off the FOV centre over time (Fig. 6)
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return None
    return {k: [float(r[k]) for r in rows] for k in rows[0] if k != "png"}


def read_tum(path):
    xs, ys, zs, ts = [], [], [], []
    if not os.path.exists(path):
        return None
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            v = line.split()
            ts.append(float(v[0]))
            xs.append(float(v[1]))
            ys.append(float(v[2]))
            zs.append(float(v[3]))
    return {"t": ts, "x": xs, "y": ys, "z": zs}


def map_panel(ax, cloud, title, trajs=()):
    if cloud is not None:
        sc = ax.scatter(cloud["x"], cloud["y"], c=cloud["z"], s=0.2, cmap="viridis", linewidths=0)
        plt.colorbar(sc, ax=ax, label="z [m]", shrink=0.8)
    for traj, style, label in trajs:
        if traj is not None:
            ax.plot(traj["x"], traj["y"], style, lw=1.0, label=label)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title, fontsize=9)
    if trajs:
        ax.legend(fontsize=7, loc="upper right")


def main():
    out = sys.argv[1]
    res = json.load(open(os.path.join(out, "results.json")))
    seeds = res["seeds"]
    s0 = seeds[0]
    runs = os.path.join(out, "runs")
    fig_dir = os.path.join(out, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    quick = " (QUICK MODE: shortened runs)" if res.get("quick") else ""

    # Fig. 3(d)/(e): maps of the indoor localization runs.
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    for ax, key, run in ((axes[0], "tilted_earol", f"loc_tilted_earol_s{s0}"),
                         (axes[1], "upright_baseline", f"loc_upright_baseline_s{s0}")):
        cloud = read_csv(os.path.join(fig_dir, f"loc_map_{key}.csv"))
        est = read_tum(os.path.join(runs, run, "trajectory.tum"))
        ref = read_tum(os.path.join(runs, run, "ground_truth.tum"))
        if est and ref and est["x"] and ref["x"]:
            # The odometry (and its map) start at their own origin: shift the ground truth by
            # its first position so both start together (translation only, for display).
            dx, dy = est["x"][0] - ref["x"][0], est["y"][0] - ref["y"][0]
            ref["x"] = [x + dx for x in ref["x"]]
            ref["y"] = [y + dy for y in ref["y"]]
        z = res["items"]["localization"][key]["z_drift_max_m"]["mean"]
        map_panel(ax, cloud, f"{key.replace('_', ' ')}, seed {s0}, odometry frame\n"
                  f"mean max |dz| over seeds {z if z is None else round(z, 3)} m{quick}",
                  ((ref, "k-", "ground truth"), (est, "r--", "estimate")))
    fig.tight_layout()
    fig.savefig(os.path.join(fig_dir, "fig3_maps.png"), dpi=130)
    plt.close(fig)

    # Fig. 4(f): outdoor trajectory over the map.
    fig, ax = plt.subplots(figsize=(7, 6))
    cloud = read_csv(os.path.join(fig_dir, "outdoor_map.csv"))
    est = read_tum(os.path.join(runs, f"outdoor_s{s0}", "trajectory_estimated.tum"))
    ref = read_tum(os.path.join(runs, f"outdoor_s{s0}", "trajectory_true.tum"))
    err = res["items"]["outdoor"]["map_error_median_m"]["mean"]
    map_panel(ax, cloud, f"outdoor, seed {s0}: map and trajectory\nmedian map error over seeds "
              f"{err if err is None else round(err, 3)} m{quick}", ((ref, "k-", "true"), (est, "r--", "estimate")))
    fig.tight_layout()
    fig.savefig(os.path.join(fig_dir, "fig4_outdoor.png"), dpi=130)
    plt.close(fig)

    # Fig. 5: global entropy over task steps.
    fig, ax = plt.subplots(figsize=(8, 4))
    for mode, color in (("perception", "tab:blue"), ("differential", "tab:orange")):
        for i, s in enumerate(seeds):
            e = read_csv(os.path.join(runs, f"track_{mode}_s{s}", "global_entropy.csv"))
            if e is None:
                continue
            ax.plot(e["t_s"], e["global_entropy_bits"], color=color, lw=1.6 if s == s0 else 0.5,
                    alpha=1.0 if s == s0 else 0.5, label=f"{mode} yaw" if i == 0 else None)
    ax.set_xlabel("task time [s]")
    ax.set_ylabel("global map entropy [bit]")
    ax.set_title(f"global entropy over task steps (bold: seed {s0}, thin: other seeds){quick}", fontsize=9)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(fig_dir, "fig5_entropy.png"), dpi=130)
    plt.close(fig)

    fig, axes = plt.subplots(2, 6, figsize=(16, 5.5))
    for row, mode in enumerate(("perception", "differential")):
        steps = os.path.join(runs, f"track_{mode}_s{s0}", "entropy_steps.csv")
        times = read_csv(steps)
        for k in range(6):
            ax = axes[row][k]
            ax.axis("off")
            png = os.path.join(runs, f"track_{mode}_s{s0}", f"entropy_step_{k + 1}.png")
            if os.path.exists(png):
                ax.imshow(mpimg.imread(png), interpolation="nearest")
                t = times["t_s"][k] if times else float("nan")
                bits = times["total_bits"][k] if times else float("nan")
                ax.set_title(f"{mode}, t={t:.0f} s\n{bits:.0f} bit", fontsize=8)
    fig.suptitle(f"2-D global entropy (summed over heights), seed {s0}; red = low entropy (known), purple = high (unknown){quick}", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(fig_dir, "fig5_entropy_images.png"), dpi=110)
    plt.close(fig)

    # Fig. 6: tracking error over time.
    fig, ax = plt.subplots(figsize=(8, 4))
    for mode, color in (("perception", "tab:blue"), ("differential", "tab:orange")):
        e = read_csv(os.path.join(runs, f"track_{mode}_s{s0}", "tracking_error.csv"))
        if e is None:
            continue
        ax.plot(e["t_s"], e["angle_off_center_deg"], color=color, lw=0.8, label=f"{mode} yaw")
        if mode == "perception" and "line_of_sight" in e:
            # Steps the metrics do not count: the ring out of line of sight or modelled range.
            t, los = e["t_s"], e["line_of_sight"]
            start = None
            for i, v in enumerate(los + [1.0]):
                if v == 0.0 and start is None:
                    start = t[i]
                elif v != 0.0 and start is not None:
                    ax.axvspan(start, t[min(i, len(t) - 1)], color="gray", alpha=0.15, lw=0)
                    start = None
    ax.axhline(32, color="gray", ls=":", lw=0.8, label="paper: perception ≤ 32°")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("target angle off FOV centre [deg]")
    ax.set_ylim(0, 185)
    ax.set_title(f"tracking error over time, seed {s0} (shaded: ring out of line of sight or range, not counted){quick}", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(fig_dir, "fig6_tracking_error.png"), dpi=130)
    plt.close(fig)
    print("figures written to", fig_dir)


if __name__ == "__main__":
    main()
