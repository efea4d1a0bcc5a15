#!/usr/bin/env bash
# record_user_world.sh EAROL TOOL OUT: `earol record` with worlds and paths a user brings.
# A PCD room with 200 far outliers is refused without outlier removal (naming
# --world-voxel-m) and recorded with it (200 removed); a TUM circle sampled every 0.3 s is
# flown where it is (the ground truth stays on the circle) and smoothly (LIO keeps track); a
# path 300 m away is refused naming --path-anchor start, and flown from the world's start with
# it; paths beyond the platform's body rate or thrust are refused naming time and value; a
# cloud without a floor is refused until --ground-z gives it one; `bench localization` takes the
# same worlds and paths.
set -u
earol=$1; tool=$2; out=$3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$out" && mkdir -p "$out" || fail "cannot create $out"
py() { /usr/bin/python3 "$@"; }
py "$tool" room "$out/room.pcd" && py "$tool" room "$out/walls.pcd" --no-floor &&
  py "$tool" circle "$out/sparse.tum" 0.3 6 6.5 && py "$tool" circle "$out/far.tum" 0.1 250 250 &&
  py "$tool" circle "$out/spin.tum" 0.02 6 6.5 8.0 && py "$tool" shake "$out/shake.tum" ||
  fail "test inputs"
refused() {  # refused WHAT TEXT... -- ARGS: exit 2 and every TEXT in the one-line message
  local what=$1; shift
  local texts=()
  while [ "$1" != "--" ]; do texts+=("$1"); shift; done
  shift
  local msg rc
  msg=$("$earol" record "$@" 2>&1 >/dev/null); rc=$?
  [ "$rc" -eq 2 ] || fail "$what: exit $rc (expected 2): $msg"
  [ "$(printf '%s\n' "$msg" | wc -l)" -eq 1 ] || fail "$what: not one line: $msg"
  for t in "${texts[@]}"; do
    case "$msg" in *"$t"*) ;; *) fail "$what: '$t' missing from: $msg" ;; esac
  done
}
common=(--duration-s 10 --mount tilted --seed 2)

refused "far outliers kept" "too large for voxel" "--world-voxel-m" -- \
  --world "$out/room.pcd" --world-outliers off --path "$out/sparse.tum" --out "$out/x.bag"
refused "path far from the world" "outside the world" "--path-anchor start" -- \
  --world "$out/room.pcd" --path "$out/far.tum" --out "$out/x.bag"
refused "spinning path" "body rate" "deg/s" "t = " -- \
  --world "$out/room.pcd" --path "$out/spin.tum" --out "$out/x.bag"
refused "shaking path" "m/s^2" "t = " -- \
  --world "$out/room.pcd" --path "$out/shake.tum" --out "$out/x.bag"
refused "no floor below the path" "nothing below" "--ground-z" -- \
  --world "$out/walls.pcd" --path "$out/sparse.tum" --out "$out/x.bag"

# The sparse circle in the room with outliers: recorded where it is, LIO keeps track.
"$earol" record "${common[@]}" --world "$out/room.pcd" --path "$out/sparse.tum" \
  --out "$out/sparse.bag" --json "$out/sparse.json" >/dev/null 2>"$out/sparse.err" ||
  fail "record sparse: $(cat "$out/sparse.err")"
grep -q '"world_outliers_removed": 200' "$out/sparse.json" || fail "outliers removed: $(cat "$out/sparse.json")"
py - "$out/sparse.gt.tum" <<'PY' || fail "sparse circle not flown where it is"
import math, sys
rows = [[float(v) for v in l.split()] for l in open(sys.argv[1]) if l.strip() and l[0] != "#"]
air = [r for r in rows if r[3] > 1.19]
assert len(air) > 200, len(air)
rad = [math.hypot(r[1] - 6.0, r[2] - 6.5) for r in air]
assert max(abs(x - 2.5) for x in rad) < 0.05, (min(rad), max(rad))
PY
"$earol" lio --bag "$out/sparse.bag" --out "$out/lio_sparse" >/dev/null 2>"$out/lio.err" ||
  fail "lio lost track on the sparse-path recording: $(tail -n1 "$out/lio.err")"

# The far path with --path-anchor start: flown from the world's start instead.
"$earol" record "${common[@]}" --world "$out/room.pcd" --path "$out/far.tum" --path-anchor start \
  --out "$out/far.bag" >/dev/null 2>"$out/far.err" || fail "record far --path-anchor start: $(cat "$out/far.err")"
py - "$out/far.gt.tum" <<'PY' || fail "anchored path does not start at the world's start"
import sys
rows = [[float(v) for v in l.split()] for l in open(sys.argv[1]) if l.strip() and l[0] != "#"]
x, y = rows[0][1], rows[0][2]
assert 3.0 < x < 9.0 and 3.0 < y < 9.0, (x, y)  # the room's middle, not 250 m away
PY

# A cloud without a floor flies once --ground-z gives it one.
"$earol" record "${common[@]}" --world "$out/walls.pcd" --ground-z 0 --path "$out/sparse.tum" \
  --out "$out/walls.bag" >/dev/null 2>"$out/walls.err" || fail "record --ground-z: $(cat "$out/walls.err")"
# bench localization takes the same worlds and paths: the PCD room and a YAML world.
"$earol" bench localization --world "$out/room.pcd" --path "$out/sparse.tum" --duration-s 8 \
  --json "$out/bench_pcd.json" >/dev/null 2>"$out/bench.err" || fail "bench localization on a PCD world: $(cat "$out/bench.err")"
"$earol" bench localization --world config/worlds/warehouse.yaml --duration-s 8 \
  --json "$out/bench_yaml.json" >/dev/null 2>"$out/bench.err" || fail "bench localization on a YAML world: $(cat "$out/bench.err")"
for j in bench_pcd bench_yaml; do
  py - "$out/$j.json" <<'PY' || fail "$j: $(cat "$out/$j.json")"
import json, math, sys
j = json.load(open(sys.argv[1]))
assert not j["diverged"] and math.isfinite(j["ate_rmse_m"]) and j["ate_rmse_m"] < 0.3, j["ate_rmse_m"]
PY
done
echo "ok: refusals name the problem; outliers removed, sparse path flown in place, anchored path, ground added"
