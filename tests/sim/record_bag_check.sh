#!/usr/bin/env bash
# record_bag_check.sh EAROL PYTHON DIR: `earol record` a short maze flight twice with the same
# seed (identical bytes required) and once with another seed (different bytes), then check with
# Debian's python3-rosbag that the bag lists the three topics with the right types and counts
# and that a CustomMsg decodes from the stored definition.
set -eu
earol=$1; python=$2; dir=$3
rm -rf "$dir"; mkdir -p "$dir"
"$earol" record --world maze --mount tilted --seed 7 --duration-s 3 --out "$dir/a.bag" --json "$dir/a.json" 2>/dev/null
"$earol" record --world maze --mount tilted --seed 7 --duration-s 3 --out "$dir/b.bag" 2>/dev/null
"$earol" record --world maze --mount tilted --seed 8 --duration-s 3 --out "$dir/c.bag" 2>/dev/null
cmp "$dir/a.bag" "$dir/b.bag" || { echo "same seed gave different bags"; exit 1; }
cmp "$dir/a.gt.tum" "$dir/b.gt.tum" || { echo "same seed gave different ground truth"; exit 1; }
if cmp -s "$dir/a.bag" "$dir/c.bag"; then echo "different seeds gave identical bags"; exit 1; fi
[ "$(grep -vc '^#' "$dir/a.gt.tum")" = 301 ] || { echo "a.gt.tum should hold 301 poses"; exit 1; }
"$python" - "$dir/a.bag" <<'PY'
import sys
import rosbag
bag = rosbag.Bag(sys.argv[1])
info = bag.get_type_and_topic_info()
want = {"/livox/imu": ("sensor_msgs/Imu", 601),
        "/livox/lidar": ("livox_ros_driver2/CustomMsg", 30),
        "/ground_truth": ("geometry_msgs/PoseStamped", 301)}
got = {t: (v.msg_type, v.message_count) for t, v in info.topics.items()}
assert got == want, "topics %r, expected %r" % (got, want)
assert info.msg_types["livox_ros_driver2/CustomMsg"] == "e4d6829bdfe657cb6c21a746c86b21a6"
n = 0
for _, msg, t in bag.read_messages(topics=["/livox/lidar"]):
    assert msg.point_num == len(msg.points) > 5000, msg.point_num
    offsets = [p.offset_time for p in msg.points]
    assert offsets == sorted(offsets) and offsets[-1] < 100000000, "offsets not within the 0.1 s frame"
    assert all(p.line < 4 for p in msg.points)
    n += 1
assert n == 30
for _, msg, t in bag.read_messages(topics=["/livox/imu"]):
    a = msg.linear_acceleration
    norm = (a.x ** 2 + a.y ** 2 + a.z ** 2) ** 0.5
    assert abs(norm - 1.0) < 0.05, "at rest the MID360 IMU reads 1 g, got %f" % norm
    break
print("python3-rosbag: ok", got)
PY
