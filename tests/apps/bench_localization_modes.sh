#!/usr/bin/env bash
# bench_localization_modes.sh EXE OUT: `earol bench localization --mode earol,baseline` runs
# both odometry modes over ONE recording and gives each mode exactly what a separate run of
# that mode gives (the recording is a function of the seed); several modes need {mode} in
# --json/--out; --no-bag leaves the bag out of --out.
set -u
exe=$1; out=$2
rm -rf "$out"; mkdir -p "$out"
common=(bench localization --world maze --mount tilted --seed 3 --duration-s 6)
"$exe" "${common[@]}" --mode earol,baseline --json "$out/both/{mode}.json" --out "$out/both_{mode}" --no-bag > "$out/both.log" 2>&1 \
  || { echo "--mode earol,baseline failed"; cat "$out/both.log"; exit 1; }
"$exe" "${common[@]}" --mode baseline --json "$out/baseline_alone.json" > "$out/alone.log" 2>&1 \
  || { echo "--mode baseline failed"; cat "$out/alone.log"; exit 1; }
[ -f "$out/both_earol/trajectory.tum" ] && [ -f "$out/both_baseline/ground_truth.tum" ] \
  || { echo "--out {mode} folders incomplete"; ls -R "$out"; exit 1; }
[ ! -e "$out/both_earol/recording.bag" ] || { echo "--no-bag wrote a bag"; exit 1; }
# The map-frame trajectory and its gravity: earol eval levels them as the bench did.
"$exe" eval --est "$out/both_earol/trajectory_map.tum" --est-gravity "$out/both_earol/gravity_map.txt" \
  --ref "$out/both_earol/ground_truth.tum" --json "$out/eval_map.json" > "$out/eval.log" 2>&1 \
  || { echo "eval of trajectory_map.tum failed"; cat "$out/eval.log"; exit 1; }
"$exe" eval --est "$out/both_earol/trajectory.tum" --ref "$out/both_earol/ground_truth.tum" \
  --json "$out/eval_out.json" > "$out/eval2.log" 2>&1 \
  || { echo "eval of trajectory.tum failed"; cat "$out/eval2.log"; exit 1; }
"$exe" "${common[@]}" --mode earol,baseline --json "$out/no_placeholder.json" 2> "$out/err.txt"
code=$?
[ "$code" = 2 ] || { echo "several modes without {mode}: exit $code, expected 2"; exit 1; }
grep -q "must contain {mode}" "$out/err.txt" || { echo "no message:"; cat "$out/err.txt"; exit 1; }
"$exe" "${common[@]}" --mode earol,fastlio --json "$out/{mode}.json" 2> "$out/err2.txt"
code=$?
[ "$code" = 2 ] && grep -q "'fastlio'" "$out/err2.txt" || { echo "bad mode: exit $code"; cat "$out/err2.txt"; exit 1; }
/usr/bin/python3 - "$out" <<'PY'
import json, math, sys
d = sys.argv[1]
e, b, alone = (json.load(open(f"{d}/{p}")) for p in ("both/earol.json", "both/baseline.json", "baseline_alone.json"))
assert e["mode"] == "earol" and b["mode"] == "baseline", (e["mode"], b["mode"])
assert e["modes_on_recording"] == ["earol", "baseline"], e["modes_on_recording"]
for k in ("ate_rmse_m", "ate_max_m", "z_drift_max_m", "z_drift_max_m_levelled",
          "z_drift_max_m_levelled_final", "rpe_trans_pct", "matched_poses", "scans",
          "degenerate_scans", "points_per_scan_mean"):
    assert b[k] == alone[k], (k, b[k], alone[k])
m = json.load(open(f"{d}/eval_map.json"))
for k in ("z_drift_max_m_levelled", "z_drift_max_m_levelled_final"):
    assert abs(m[k] - e[k]) < 1e-9, (k, m[k], e[k])
# The output is levelled pose by pose already: evaluated as it is, it gives the same figure
# (up to the levelling's centre, the start position, versus the pose after the rest).
o = json.load(open(f"{d}/eval_out.json"))
assert abs(o["z_drift_max_m_levelled"] - m["z_drift_max_m_levelled"]) < 1e-3, (o, m)
assert e["ate_rmse_m"] != b["ate_rmse_m"], "the two modes gave the same trajectory"
assert e["record_cpu_s"] == b["record_cpu_s"] > 0.0 and e["lio_cpu_s"] > 0.0, (e["record_cpu_s"], e["lio_cpu_s"])
assert all(math.isfinite(j["ate_rmse_m"]) and j["ate_rmse_m"] < 0.3 for j in (e, b)), (e["ate_rmse_m"], b["ate_rmse_m"])
print("ok:", e["ate_rmse_m"], b["ate_rmse_m"], "record", e["record_cpu_s"], "s CPU")
PY
