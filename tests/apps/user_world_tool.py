#!/usr/bin/python3
"""Test-side worlds and paths for record_user_world.sh, from closed forms.

  room OUT.pcd [--no-floor]   a 12 x 12 x 3 m room (floor, 4 walls, 3 pillars; 0.1 m spacing)
                              and 200 far outliers 30-60 m below, spread over +-300 m
  circle OUT.tum DT CX CY [YAW_RATE]  a 2.5 m radius circle around (CX, CY) at 1.2 m, 0.8 m/s,
                              sampled every DT s; yaw along the travel, plus YAW_RATE rad/s
  shake OUT.tum               a 2 Hz, 2 m side-to-side shake at 1.2 m (about 320 m/s^2)
"""
import math
import random
import sys


def room(out, floor):
    random.seed(1)
    pts = []

    def plane(axis, fixed, a_rng, b_rng):
        others = [i for i in range(3) if i != axis]
        na = int(round((a_rng[1] - a_rng[0]) / 0.1)) + 1
        nb = int(round((b_rng[1] - b_rng[0]) / 0.1)) + 1
        for i in range(na):
            for k in range(nb):
                p = [0.0, 0.0, 0.0]
                p[axis] = fixed
                p[others[0]] = a_rng[0] + 0.1 * i
                p[others[1]] = b_rng[0] + 0.1 * k
                pts.append(p)

    if floor:
        plane(2, 0.0, (0, 12), (0, 12))
    plane(0, 0.0, (0, 12), (0, 3))
    plane(0, 12.0, (0, 12), (0, 3))
    plane(1, 0.0, (0, 12), (0, 3))
    plane(1, 12.0, (0, 12), (0, 3))
    for cx, cy in ((4, 4), (8, 7), (4, 9)):
        for x0 in (cx - 0.3, cx + 0.3):
            plane(0, x0, (cy - 0.3, cy + 0.3), (0, 3))
        for y0 in (cy - 0.3, cy + 0.3):
            plane(1, y0, (cx - 0.3, cx + 0.3), (0, 3))
    for _ in range(200):
        pts.append([random.uniform(-300, 300), random.uniform(-300, 300),
                    random.uniform(-60, -30)])
    with open(out, "w") as f:
        f.write("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n")
        f.write("WIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA ascii\n" %
                (len(pts), len(pts)))
        for p in pts:
            f.write("%.3f %.3f %.3f\n" % tuple(p))


def write_tum(out, rows):
    with open(out, "w") as f:
        for t, x, y, z, yaw in rows:
            f.write("%.6f %.6f %.6f %.6f 0 0 %.9f %.9f\n" %
                    (100 + t, x, y, z, math.sin(yaw / 2), math.cos(yaw / 2)))


def circle(out, dt, cx, cy, yaw_rate=0.0):
    r, v = 2.5, 0.8
    n = int(2 * math.pi * r / v / dt) + 1
    rows = []
    for i in range(n):
        t = i * dt
        a = v * t / r
        rows.append((t, cx + r * math.cos(a), cy + r * math.sin(a), 1.2,
                     a + math.pi / 2 + yaw_rate * t))
    write_tum(out, rows)


def shake(out):
    rows = [(0.02 * i, 6 + 2 * math.sin(2 * math.pi * 2 * 0.02 * i), 6, 1.2, 0.0)
            for i in range(500)]
    write_tum(out, rows)


if __name__ == "__main__":
    a = sys.argv
    if a[1] == "room":
        room(a[2], "--no-floor" not in a)
    elif a[1] == "circle":
        circle(a[2], float(a[3]), float(a[4]), float(a[5]), float(a[6]) if len(a) > 6 else 0.0)
    elif a[1] == "shake":
        shake(a[2])
    else:
        sys.stderr.write(__doc__)
        sys.exit(2)
