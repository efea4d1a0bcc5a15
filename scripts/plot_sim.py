#!/usr/bin/python3
"""Plots of an `earol sim` run: top-down trajectories over the map, and errors over time.

Usage: plot_sim.py OUT_DIR   (reads trajectory_*.tum, map.pcd, tracking_error.csv from OUT_DIR)
Uses Debian's python3-matplotlib and python3-numpy (/usr/bin/python3).
"""
import os
import struct
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_tum(path):
    if not os.path.exists(path):
        return np.zeros((0, 8))
    data = np.loadtxt(path, ndmin=2)
    return data if data.size else np.zeros((0, 8))


def read_pcd_xyz(path):
    """Reads the x, y, z float fields of an ASCII or binary PCD file (as earol writes them)."""
    if not os.path.exists(path):
        return np.zeros((0, 3))
    with open(path, "rb") as f:
        header = {}
        while True:
            line = f.readline().decode("ascii", "replace").strip()
            if not line:
                return np.zeros((0, 3))
            key, _, value = line.partition(" ")
            header[key.upper()] = value.split()
            if key.upper() == "DATA":
                break
        fields = header["FIELDS"]
        sizes = [int(s) for s in header["SIZE"]]
        counts = [int(c) for c in header.get("COUNT", ["1"] * len(fields))]
        n = int(header["POINTS"][0])
        mode = header["DATA"][0]
        if mode == "ascii":
            rows = np.loadtxt(f, ndmin=2)
            idx = [fields.index(c) for c in ("x", "y", "z")]
            return rows[:, idx]
        if mode != "binary":
            return np.zeros((0, 3))
        stride = sum(s * c for s, c in zip(sizes, counts))
        raw = f.read(stride * n)
        offsets, off = {}, 0
        for name, s, c in zip(fields, sizes, counts):
            offsets[name] = off
            off += s * c
        pts = np.zeros((n, 3))
        for i in range(n):
            base = i * stride
            pts[i] = [struct.unpack_from("<f", raw, base + offsets[c])[0] for c in ("x", "y", "z")]
        return pts


def main(out):
    est = read_tum(os.path.join(out, "trajectory_estimated.tum"))
    ref = read_tum(os.path.join(out, "trajectory_true.tum"))
    pts = read_pcd_xyz(os.path.join(out, "map.pcd"))

    fig, ax = plt.subplots(figsize=(8, 7))
    if len(pts):
        keep = pts[:, 2] > 0.2  # drop the floor so that walls stand out
        ax.scatter(pts[keep, 0], pts[keep, 1], s=0.2, c="0.5", label="map (z > 0.2 m)")
    if len(ref):
        ax.plot(ref[:, 1], ref[:, 2], "k-", lw=1.5, label="true")
    if len(est):
        ax.plot(est[:, 1], est[:, 2], "r--", lw=1.2, label="estimated (LIO)")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("earol sim: top-down trajectory over the map")
    ax.legend(loc="best")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "trajectory_topdown.png"), dpi=120)
    plt.close(fig)

    if len(est) and len(ref):
        n = min(len(est), len(ref))
        t = ref[:n, 0]
        err = est[:n, 1:4] - ref[:n, 1:4]
        fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        axes[0].plot(t, np.linalg.norm(err[:, :2], axis=1), label="horizontal")
        axes[0].plot(t, np.abs(err[:, 2]), label="vertical |z|")
        axes[0].set_ylabel("position error [m]")
        axes[0].legend()
        tracking = os.path.join(out, "tracking_error.csv")
        if os.path.exists(tracking):
            data = np.loadtxt(tracking, delimiter=",", skiprows=1, ndmin=2)
            if data.size:
                axes[1].plot(data[:, 0], data[:, 1], label="target off FOV centre")
                axes[1].legend()
        axes[1].set_ylabel("angle [deg]")
        axes[1].set_xlabel("t [s]")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "errors.png"), dpi=120)
        plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_sim.py OUT_DIR")
    main(sys.argv[1])
