#!/usr/bin/python3
"""ros1_result_check.py RESULT.bag TRAJECTORY.tum MAP_POINTS: checks an `earol lio --format ros1`
result with python3-rosbag (not earol's code): every message decodes through the definitions
stored in the bag, each MD5 sum equals the one genmsg's rule gives for that definition text
(computed here), the odometry and tf poses equal the TUM trajectory, the path holds every pose
and the map cloud has MAP_POINTS x, y, z float32 points in the `map` frame."""
import hashlib
import math
import sys

import rosbag

BUILTIN = {"bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32",
           "int64", "uint64", "float32", "float64", "string", "time", "duration"}


def split_definition(main_type, text):
    """{type: [lines]} from a gencpp-layout definition (main message, then MSG: sections)."""
    sections = {}
    current, lines = main_type, []
    for line in text.split("\n"):
        if line.startswith("=" * 10):
            sections[current] = lines
            current, lines = None, []
        elif current is None and line.startswith("MSG: "):
            current = line[5:].strip()
        else:
            lines.append(line)
    sections[current] = lines
    return sections


def resolve(t, package):
    base = t.split("[")[0]
    if base in BUILTIN:
        return None
    if base == "Header":
        return "std_msgs/Header"
    return base if "/" in base else package + "/" + base


def md5_of(type_name, sections, memo):
    if type_name in memo:
        return memo[type_name]
    package = type_name.split("/")[0]
    constants, fields = [], []
    for raw in sections[type_name]:
        line = raw.split("#")[0].strip()
        if not line:
            continue
        t, rest = line.split(None, 1)
        if "=" in rest and t.split("[")[0] in BUILTIN and t != "string":
            name, value = rest.split("=", 1)
            constants.append("%s %s=%s" % (t, name.strip(), value.strip()))
            continue
        sub = resolve(t, package)
        name = rest.strip()
        fields.append("%s %s" % (t, name) if sub is None else
                      "%s %s" % (md5_of(sub, sections, memo), name))
    memo[type_name] = hashlib.md5("\n".join(constants + fields).encode()).hexdigest()
    return memo[type_name]


def quat_close(a, b):
    return min(sum((x - y) ** 2 for x, y in zip(a, b)),
               sum((x + y) ** 2 for x, y in zip(a, b))) < 1e-10


def main(bag_path, tum_path, map_points):
    tum = []
    for line in open(tum_path):
        if line.strip() and not line.startswith("#"):
            tum.append([float(v) for v in line.split()])
    bag = rosbag.Bag(bag_path)
    for c in bag._connections.values():
        want = md5_of(c.datatype, split_definition(c.datatype, c.msg_def), {})
        assert c.md5sum == want, "%s %s: md5 %s, the definition gives %s" % (
            c.topic, c.datatype, c.md5sum, want)
    msgs = {}
    for topic, msg, t in bag.read_messages():
        msgs.setdefault(topic, []).append((msg, t))
    counts = {k: len(v) for k, v in msgs.items()}
    want_counts = {"/odometry": len(tum), "/tf": len(tum), "/tf_static": 1, "/path": 1, "/map": 1}
    assert counts == want_counts, (counts, want_counts)
    for (msg, t), row in zip(msgs["/odometry"], tum):
        assert msg._type == "nav_msgs/Odometry"
        assert msg.header.frame_id == "odom" and msg.child_frame_id == "base_link"
        assert abs(msg.header.stamp.to_sec() - row[0]) < 1e-6, (msg.header.stamp.to_sec(), row)
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        assert max(abs(a - b) for a, b in zip((p.x, p.y, p.z), row[1:4])) < 1e-5, (p, row)
        assert quat_close((q.x, q.y, q.z, q.w), row[4:8]), (q, row)
    for (msg, t), row in zip(msgs["/tf"], tum):
        assert len(msg.transforms) == 1
        tf = msg.transforms[0]
        assert tf.header.frame_id == "odom" and tf.child_frame_id == "base_link"
        v = tf.transform.translation
        assert max(abs(a - b) for a, b in zip((v.x, v.y, v.z), row[1:4])) < 1e-5
    static = msgs["/tf_static"][0][0].transforms
    assert [(s.header.frame_id, s.child_frame_id) for s in static] == [
        ("map", "odom"), ("base_link", "livox_frame")], static
    path = msgs["/path"][0][0]
    assert path.header.frame_id == "map" and len(path.poses) == len(tum)
    last = path.poses[-1].pose.position
    assert max(abs(a - b) for a, b in zip((last.x, last.y, last.z), tum[-1][1:4])) < 1e-5
    cloud = msgs["/map"][0][0]
    assert cloud.header.frame_id == "map"
    assert [(f.name, f.offset, f.datatype, f.count) for f in cloud.fields] == [
        ("x", 0, 7, 1), ("y", 4, 7, 1), ("z", 8, 7, 1)]
    assert cloud.width * cloud.height == map_points, (cloud.width, map_points)
    assert len(cloud.data) == 12 * map_points and cloud.point_step == 12
    print("ok: %d poses, %d map points, md5 sums match their definitions" % (len(tum), map_points))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2], int(sys.argv[3])))
