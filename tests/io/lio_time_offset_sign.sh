#!/usr/bin/env bash
# lio_time_offset_sign.sh EAROL OUT: the IMU–LiDAR time offset has one sign convention,
# FAST-LIO's (IMU clock − LiDAR clock, added to LiDAR stamps): the same offset given as
# common/time_offset_lidar_to_imu (the bag reader) and as earol/lidar_time_offset_s (the
# odometry) gives the same trajectory, byte for byte, and the opposite offset another one.
set -u
earol=$1; out=$2
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$out" && mkdir -p "$out" || fail "cannot create $out"
"$earol" record --world maze --mount tilted --seed 5 --duration-s 6 --format mcap \
  --out "$out/rec.mcap" >/dev/null 2>&1 || fail "record"
printf 'common:\n  time_offset_lidar_to_imu: 0.004\n' >"$out/bag.yaml"
printf 'earol:\n  lidar_time_offset_s: 0.004\n' >"$out/lio.yaml"
printf 'earol:\n  lidar_time_offset_s: -0.004\n' >"$out/opposite.yaml"
for c in bag lio opposite; do
  "$earol" lio --bag "$out/rec.mcap" --config "$out/$c.yaml" --out "$out/$c" >/dev/null \
    2>"$out/$c.err" || fail "lio --config $c.yaml: $(cat "$out/$c.err")"
done
cmp -s "$out/bag/trajectory.tum" "$out/lio/trajectory.tum" ||
  fail "common/time_offset_lidar_to_imu and earol/lidar_time_offset_s differ"
cmp -s "$out/bag/trajectory.tum" "$out/opposite/trajectory.tum" &&
  fail "the opposite offset gives the same trajectory (the offset has no effect)"
# The stamps carry the offset: +4 ms against −4 ms is 8 ms on each pose.
/usr/bin/python3 - "$out/bag/trajectory.tum" "$out/opposite/trajectory.tum" <<'PY' || fail "stamps"
import sys
a = [float(l.split()[0]) for l in open(sys.argv[1]) if l.strip() and not l.startswith("#")]
b = [float(l.split()[0]) for l in open(sys.argv[2]) if l.strip() and not l.startswith("#")]
assert len(a) > 20 and abs(len(a) - len(b)) <= 1, (len(a), len(b))
# (The first update may fall one scan apart: match stamps, not rows.)
matched = sum(any(abs(x - 0.008 - y) < 1e-6 for y in b) for x in a)
assert matched >= len(a) - 1, (matched, len(a), a[:3], b[:3])
PY
echo "ok: one sign convention for the IMU-LiDAR time offset"
