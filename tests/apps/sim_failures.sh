#!/usr/bin/env bash
# sim_failures.sh EXE OUT: a short closed-loop flight with a 2 s LiDAR dropout and a 0.3 s IMU
# gap injected mid-mission must not crash; the supervisor must hover on the lost odometry and
# resume, and summary.json must record the injected failures and the reactions.
set -u
exe=$1; out=$2
rm -rf "$out"
"$exe" sim --world maze --mission explore --seed 3 --out "$out" --max-time 16 --no-plots \
  --lidar-dropout-at 6 --imu-gap-at 11
code=$?
if [ "$code" != 0 ] && [ "$code" != 1 ]; then echo "earol sim exited with $code"; exit 1; fi
/usr/bin/python3 - "$out/summary.json" "$out/trajectory_true.tum" <<'PY'
import json, math, sys
s = json.load(open(sys.argv[1]))
truth = [[float(v) for v in line.split()] for line in open(sys.argv[2]) if line.strip()]
events = [e["what"] for e in s["events"]]
times = {e["what"]: e["t_s"] for e in s["events"]}
def first(prefix):
    for e in s["events"]:
        if e["what"].startswith(prefix):
            return e["t_s"]
    raise AssertionError(f"no event '{prefix}' in {events}")
print("\n".join(f"{e['t_s']:7.2f} {e['what']}" for e in s["events"]))
# The LiDAR dropout: injected, detected by the watchdog, FSM hovers, then resumes the mission.
t_drop = first("injected: LiDAR dropout")
t_lost = first("watchdog: no LiDAR update")
t_hover = first("fsm: mission -> hover (odometry_lost)")
t_back = first("watchdog: LiDAR updates resumed")
assert 6.0 <= t_drop < 6.2 and t_drop < t_lost <= t_drop + 0.7, (t_drop, t_lost)
assert abs(t_hover - t_lost) < 0.05, (t_hover, t_lost)
assert 8.0 <= t_back < 8.5, t_back
# The IMU gap: injected, seen by the odometry, supervisor holds and resumes.
t_gap = first("injected: IMU gap")
assert 11.0 <= t_gap < 11.01, t_gap
first("odometry: IMU gap")
first("watchdog: odometry state not advancing")
# While the IMU is out (0.3 s) the watchdog levels the vehicle and carries its weight on dead
# reckoning: the true altitude over the gap (10 Hz poses) stays within 0.1 m of its value at
# the start of the gap (holding the last command instead keeps a manoeuvre's thrust and tilt).
z_gap = [p[3] for p in truth if t_gap - 0.05 <= p[0] <= t_gap + 0.35]
assert len(z_gap) >= 3, z_gap
assert max(abs(z - z_gap[0]) for z in z_gap) < 0.1, f"altitude over the IMU gap: {z_gap}"
print("altitude over the IMU gap:", " ".join(f"{z:.3f}" for z in z_gap))
resumes = [e["t_s"] for e in s["events"] if e["what"].startswith("fsm: hover -> mission")]
assert any(r > t_back for r in resumes), f"mission not resumed after the dropout: {resumes}"
fi = s["failure_injection"]
assert fi["lidar_frames_dropped"] == 20, fi
assert fi["imu_samples_dropped"] == 60, fi
assert fi["odometry_imu_gaps"] >= 1, fi
assert 1.9 < fi["lidar_max_age_s"] < 2.6, fi
assert s["sim_time_s"] > 15.0, f"stopped early at {s['sim_time_s']} s: {s['end_reason']}"
assert math.isfinite(s["ate_rmse_m"]) and math.isfinite(s["min_clearance_m"]), s
# How well the vehicle holds position on IMU-only propagation during the dropout is the
# odometry's business (it has varied between LIO versions: 0 or 4 contacts on this flight),
# so the outcome is reported here, not asserted; the reactions above are the contract.
print("ok: failures recorded; collisions", s["collisions"], "ate", s["ate_rmse_m"])
PY
