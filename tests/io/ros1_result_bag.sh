#!/usr/bin/env bash
# ros1_result_bag.sh EAROL CHECK OUT: `earol lio --format ros1` writes DIR/result.bag (and no
# result.mcap) that `rosbag info` reads and the python3-rosbag checker CHECK decodes into the
# expected topics, types, counts, frames and poses (those of DIR/trajectory.tum).
set -u
earol=$1; check=$2; out=$3
fail() { echo "FAIL: $*"; exit 1; }
command -v rosbag >/dev/null || { echo "SKIP: no rosbag command (Debian: python3-rosbag)"; exit 0; }
rm -rf "$out" && mkdir -p "$out" || fail "cannot create $out"
"$earol" record --world maze --mount tilted --seed 3 --duration-s 7 --out "$out/rec.bag" \
  >/dev/null 2>&1 || fail "record"
"$earol" lio --bag "$out/rec.bag" --out "$out/lio" --format ros1 >/dev/null 2>"$out/lio.err" ||
  fail "lio --format ros1: $(cat "$out/lio.err")"
[ -s "$out/lio/result.bag" ] || fail "no result.bag"
[ -e "$out/lio/result.mcap" ] && fail "result.mcap written besides result.bag"
info=$(rosbag info "$out/lio/result.bag" 2>&1) || fail "rosbag info: $info"
poses=$(grep -vc '^#' "$out/lio/trajectory.tum")
for re in "/odometry +$poses msgs +: nav_msgs/Odometry" "/tf +$poses msgs +: tf2_msgs/TFMessage" \
          "/tf_static +1 msg +: tf2_msgs/TFMessage" "/path +1 msg +: nav_msgs/Path" \
          "/map +1 msg +: sensor_msgs/PointCloud2"; do
  printf '%s\n' "$info" | grep -qE "$re" || fail "rosbag info lacks '$re': $info"
done
points=$(grep -a '^POINTS ' "$out/lio/map.pcd" | cut -d' ' -f2)
/usr/bin/python3 "$check" "$out/lio/result.bag" "$out/lio/trajectory.tum" "$points" ||
  fail "python3-rosbag check"
