#!/usr/bin/env bash
# bench_localization_laps.sh EXE OUT: `earol bench localization --laps` streams the repeated
# outdoor flight into the odometry and writes the memory-over-time fields; --out is refused.
set -u
exe=$1; out=$2
rm -rf "$out"; mkdir -p "$out"
"$exe" bench localization --world outdoor --mount tilted --mode earol --seed 1 --laps 2 \
  --duration-s 21 --rss-every-s 10 --json "$out/laps.json"
code=$?
if [ "$code" != 0 ]; then echo "earol bench localization --laps exited with $code"; exit 1; fi
"$exe" bench localization --world outdoor --laps 2 --out "$out/bag" --json "$out/bad.json" 2> "$out/err.txt"
code=$?
[ "$code" = 2 ] || { echo "--laps with --out: exit $code, expected 2"; exit 1; }
grep -q -- "--out cannot be used with --laps" "$out/err.txt" || { echo "no message:"; cat "$out/err.txt"; exit 1; }
/usr/bin/python3 - "$out/laps.json" <<'PY'
import json, math, sys
j = json.load(open(sys.argv[1]))
rss = j["rss_mb_over_time"]; vox = j["matching_map_voxels_over_time"]
assert [t for t, _ in rss] == [0.0, 10.0, 20.0], rss
assert all(math.isfinite(m) and m > 1.0 for _, m in rss), rss
assert j["peak_rss_mb"] >= max(m for _, m in rss) - 1e-9, (j["peak_rss_mb"], rss)
buf = j["run_buffers_mb_over_time"]
assert [t for t, _ in buf] == [t for t, _ in rss] and 0.0 <= buf[0][1] < buf[-1][1] < 5.0, buf
assert j["global_map_kept"] is True
assert vox[0][1] == 0 and vox[-1][1] > 0, vox
assert j["laps"] == 2 and j["laps_completed"] == 0 and j["rss_mb_first_lap_end"] is None, j["laps_completed"]
assert 100.0 < j["lap_duration_s"] < 130.0, j["lap_duration_s"]
assert abs(j["sim_duration_s"] - 21.0) < 0.02, j["sim_duration_s"]
assert math.isfinite(j["ate_rmse_m"]) and j["ate_rmse_m"] < 0.5 and not j["diverged"], j["ate_rmse_m"]
assert j["scans"] > 150, j["scans"]
print("ok:", rss, j["ate_rmse_m"])
PY
