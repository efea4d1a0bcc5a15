#!/usr/bin/env bash
# bench_tracking_smoke.sh EXE OUT: `earol bench tracking` on one maze seed flies the experiment with
# and without the target and writes the contract's fields: precision and recall from the
# simulator's labels (the target came into view and was acquired), phantom tracks counted on the
# target-free flight, the acquisition latency.
set -u
exe=$1; out=$2
rm -rf "$out"
"$exe" bench tracking --world maze --seeds 31 --jobs 2 --json "$out/tracking.json" --out "$out/runs"
code=$?
if [ "$code" != 0 ]; then echo "earol bench tracking exited with $code"; tail -20 "$out"/runs/*/log.txt; exit 1; fi
/usr/bin/python3 - "$out/tracking.json" "$out/runs" <<'PY'
import csv, json, math, os, sys
r = json.load(open(sys.argv[1]))
for k in ("detection_precision_pct", "detection_recall_pct", "acquire_latency_s_median"):
    assert isinstance(r.get(k), (int, float)) and math.isfinite(r[k]), (k, r.get(k))
assert 0.0 <= r["detection_precision_pct"] <= 100.0 and 0.0 <= r["detection_recall_pct"] <= 100.0
assert isinstance(r["phantom_tracks_confirmed"], int) and r["phantom_tracks_confirmed"] >= 0
assert r["world"] == "maze" and r["seeds"] == [31] and r["failed_runs"] == 0, r
assert r["positive_frames"] > 0 and r["acquired_flights"] == 1 and r["flights_with_target_in_sight"] == 1, r
runs = {x["run"]: x for x in r["runs"]}
assert set(runs) == {"target_s31", "no_target_s31"}, runs.keys()
assert runs["target_s31"]["with_target"] and not runs["no_target_s31"]["with_target"]
assert runs["no_target_s31"]["ring_frames_positive"] == 0  # nothing to find without the target
# The summary's counts are the per-frame log's.
rows = list(csv.DictReader(open(os.path.join(sys.argv[2], "target_s31", "ring_frames.csv"))))
pos = sum(int(x["positive"]) for x in rows)
assert pos == runs["target_s31"]["ring_frames_positive"], (pos, runs["target_s31"])
det = sum(int(x["true_detections"]) + int(x["false_detections"]) for x in rows)
assert det == runs["target_s31"]["ring_detections_total"], (det, runs["target_s31"])
print("ok:", {k: r[k] for k in ("detection_precision_pct", "detection_recall_pct", "phantom_tracks_confirmed", "acquire_latency_s_median")})
PY
