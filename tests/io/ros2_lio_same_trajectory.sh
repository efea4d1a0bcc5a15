#!/usr/bin/env bash
# ros2_lio_same_trajectory.sh EAROL TOOL OUT: one seed recorded as a ROS 1 bag, as MCAP
# (uncompressed and zstd) and, converted by the test-side writer TOOL, as a rosbag2 .db3 folder
# gives the same `earol lio` trajectory, byte for byte, from each of them.
set -u
earol=$1; tool=$2; out=$3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$out" && mkdir -p "$out" || fail "cannot create $out"
common=(--world maze --mount tilted --seed 3 --duration-s 7)
"$earol" record "${common[@]}" --format ros1 --out "$out/rec_ros1.bag" >/dev/null 2>&1 ||
  fail "record --format ros1"
"$earol" record "${common[@]}" --format mcap --out "$out/rec_mcap.mcap" >/dev/null 2>&1 ||
  fail "record --format mcap"
"$earol" record "${common[@]}" --format mcap --compression zstd --out "$out/rec_zstd.mcap" \
  >/dev/null 2>&1 || fail "record --format mcap --compression zstd"
cmp -s "$out/rec_ros1.gt.tum" "$out/rec_mcap.gt.tum" || fail "ground truth differs"
/usr/bin/python3 "$tool" mcap2db3 "$out/rec_mcap.mcap" "$out/rec_db3" || fail "mcap2db3"
for src in rec_ros1.bag rec_mcap.mcap rec_zstd.mcap rec_db3 rec_db3/rec_db3_0.db3; do
  dir="$out/lio_$(echo "$src" | tr '/.' '__')"
  "$earol" lio --bag "$out/$src" --out "$dir" >/dev/null 2>"$dir.err" ||
    fail "lio on $src: $(cat "$dir.err")"
  [ -s "$dir/trajectory.tum" ] || fail "no trajectory from $src"
done
poses=$(grep -vc '^#' "$out/lio_rec_ros1_bag/trajectory.tum")
[ "$poses" -ge 40 ] || fail "only $poses poses from the ROS 1 bag"
for src in rec_mcap_mcap rec_zstd_mcap rec_db3 rec_db3_rec_db3_0_db3; do
  cmp "$out/lio_rec_ros1_bag/trajectory.tum" "$out/lio_$src/trajectory.tum" ||
    fail "trajectory from $src differs from the ROS 1 bag's"
  cmp -s "$out/lio_rec_ros1_bag/map.pcd" "$out/lio_$src/map.pcd" ||
    fail "map from $src differs from the ROS 1 bag's"
done
# The result for viewers: one odometry and tf message per trajectory pose, the path and the map.
dump=$(/usr/bin/python3 "$tool" dump "$out/lio_rec_ros1_bag/result.mcap") || fail "result.mcap: $dump"
for line in "channel /odometry nav_msgs/msg/Odometry cdr $poses" \
            "channel /tf tf2_msgs/msg/TFMessage cdr $poses" \
            "channel /tf_static tf2_msgs/msg/TFMessage cdr 1" \
            "channel /path nav_msgs/msg/Path cdr 1" \
            "channel /map sensor_msgs/msg/PointCloud2 cdr 1"; do
  printf '%s\n' "$dump" | grep -qxF "$line" || fail "result.mcap lacks '$line': $dump"
done
grep -q '"bag_format": *"mcap"' "$out/lio_rec_mcap_mcap/stats.json" || fail "bag_format mcap"
grep -q '"bag_format": *"sqlite3"' "$out/lio_rec_db3/stats.json" || fail "bag_format sqlite3"
echo "ok: $poses poses, identical from ROS 1, MCAP, MCAP+zstd, rosbag2 folder and .db3"
