#!/usr/bin/env bash
# sim_smoke.sh EXE OUT: a whole closed-loop mission (maze explore, seed 3, five goals) must
# write every output of the contract (trajectories, summary.json with its fields), keep the
# vehicle out of the walls, and fly smoothly through the goal switches: with one control
# step on a stale reference at each switch the true body rate peaked at 9.6 rad/s, against
# 1.2 rad/s without.
set -u
exe=$1; out=$2
rm -rf "$out"
"$exe" sim --world maze --mission explore --seed 3 --out "$out" --max-time 90 --no-plots
code=$?
if [ "$code" != 0 ] && [ "$code" != 1 ]; then echo "earol sim exited with $code"; exit 1; fi
for f in summary.json trajectory_estimated.tum trajectory_true.tum; do
  [ -s "$out/$f" ] || { echo "missing $out/$f"; exit 1; }
done
/usr/bin/python3 - "$out/summary.json" <<'PY' || exit 1
import json, sys
s = json.load(open(sys.argv[1]))
need = ["success", "collisions", "min_clearance_m", "ate_rmse_m", "z_drift_max_m",
        "realtime_factor", "time_per_module", "max_body_rate_rads"]
missing = [k for k in need if k not in s]
assert not missing, f"summary.json lacks {missing}"
assert s["collisions"] == 0, f"collisions: {s['collisions']}"
assert s["success"] is True, f"mission not completed: {s['end_reason']}"
assert s["goals_reached"] == s["goals_total"] == 5, f"goals {s['goals_reached']} of {s['goals_total']}"
assert s["max_body_rate_rads"] < 3.0, f"max body rate {s['max_body_rate_rads']} rad/s on the mission"
assert any("takeoff" in e["what"] for e in s["events"]), "never took off"
assert s["ate_rmse_m"] < 0.5, f"ate {s['ate_rmse_m']}"
assert s["goal_in_known_free"] is True, "maze default: local goals in observed space"
print("ok:", {k: s[k] for k in need if k != "time_per_module"})
PY
# A bad value of an option is a one-line error (exit code 2), before any flight.
msg=$("$exe" sim --world maze --out "$out.bad" --goal-in-known-free maybe 2>&1)
code=$?
[ "$code" = 2 ] || { echo "bad --goal-in-known-free: exit code $code, expected 2"; exit 1; }
echo "$msg" | grep -q "goal-in-known-free" || { echo "error does not name the option: $msg"; exit 1; }

