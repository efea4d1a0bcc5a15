#!/usr/bin/python3
"""Test-side ROS 2 recording tool, written from the published formats independently of earol's
C++ code, using only the Python standard library (sqlite3, struct, zlib for CRC-32).

  synth OUT (--db3 | --mcap) [--unchunked] [--chunk-bytes N]
      write a synthetic recording whose values follow the formulas below (the C++ test
      evaluates the same formulas): /livox/imu (sensor_msgs/msg/Imu, acceleration in g),
      /livox/lidar (livox_ros_driver2/msg/CustomMsg), /points (sensor_msgs/msg/PointCloud2,
      Ouster layout) and /ground_truth (geometry_msgs/msg/PoseStamped).
  mcap2db3 IN.mcap OUT_DIR
      convert an MCAP file (uncompressed chunks, every chunk CRC checked) into a rosbag2 folder:
      OUT_DIR/metadata.yaml and OUT_DIR/<name>_0.db3 with the real rosbag2 SQLite schema.
  thin IN.mcap OUT.mcap AFTER_S N
      copy an MCAP recording (uncompressed chunks), keeping only the first N points of every
      livox_ros_driver2/msg/CustomMsg whose header stamp is more than AFTER_S after the first
      message's log time: a LiDAR that goes (almost) blank mid-recording.
  dump IN.mcap
      print what an MCAP file holds: per channel topic, schema name, encoding and message
      count; chunk and CRC figures; the summary's statistics; and the decoded fields of the
      first message of each sensor topic.
"""
import os
import sqlite3
import struct
import sys
import zlib

T0_NS = 1700000000250000000  # a Unix epoch, as real recordings have
MCAP_MAGIC = b"\x89MCAP0\r\n"

# ---- CDR (XCDR1, little-endian): every primitive aligned to its size from the payload start ---


class Cdr:
    def __init__(self):
        self.b = bytearray(b"\x00\x01\x00\x00")  # encapsulation: CDR_LE, options 0

    def align(self, n):
        while (len(self.b) - 4) % n:
            self.b.append(0)

    def prim(self, fmt, v):
        size = struct.calcsize("<" + fmt)
        self.align(size)
        self.b += struct.pack("<" + fmt, v)

    def string(self, s):
        data = s.encode() + b"\x00"
        self.prim("I", len(data))
        self.b += data

    def header(self, stamp_ns, frame):
        self.prim("i", stamp_ns // 1000000000)
        self.prim("I", stamp_ns % 1000000000)
        self.string(frame)


class CdrIn:
    def __init__(self, data):
        if data[0:2] != b"\x00\x01":
            raise ValueError("not little-endian CDR")
        self.b = data
        self.p = 4

    def prim(self, fmt):
        size = struct.calcsize("<" + fmt)
        while (self.p - 4) % size:
            self.p += 1
        (v,) = struct.unpack_from("<" + fmt, self.b, self.p)
        self.p += size
        return v

    def string(self):
        n = self.prim("I")
        s = self.b[self.p:self.p + n]
        self.p += n
        return s.rstrip(b"\x00").decode()


def imu_values(i):
    """IMU sample i: stamp [ns], gyro [rad/s], acceleration [g]."""
    stamp = T0_NS + 5000000 * i
    gyro = (0.01 * i, -0.02, 0.5 + 0.001 * i)
    acc = (0.01, -0.02 * i / 60.0, 1.0 + 0.0001 * i)
    return stamp, gyro, acc


def encode_imu(i):
    stamp, gyro, acc = imu_values(i)
    w = Cdr()
    w.header(stamp, "livox_frame")
    for v in (0.0, 0.0, 0.0, 1.0):
        w.prim("d", v)
    for k in range(9):
        w.prim("d", -1.0 if k == 0 else 0.0)
    for v in gyro:
        w.prim("d", v)
    for k in range(9):
        w.prim("d", 0.0)
    for v in acc:
        w.prim("d", v)
    for k in range(9):
        w.prim("d", 0.0)
    return bytes(w.b)


def livox_point(s, k):
    """Point k of scan s: offset_time [ns], x, y, z, reflectivity, tag, line."""
    return (1000 * k * (s + 1), 0.5 * k, -1.0 - 0.25 * s, 2.0, (7 * k + s) % 256, 0x10 | (k % 3), k % 4)


def encode_livox(s, n_points):
    stamp = T0_NS + 100000000 * s + 500000
    w = Cdr()
    w.header(stamp, "livox_frame")
    w.prim("Q", stamp)  # timebase
    w.prim("I", n_points)
    w.prim("B", 0)  # lidar_id
    for _ in range(3):
        w.prim("B", 0)  # rsvd
    w.prim("I", n_points)  # sequence length
    for k in range(n_points):
        off, x, y, z, refl, tag, line = livox_point(s, k)
        w.prim("I", off)
        w.prim("f", x)
        w.prim("f", y)
        w.prim("f", z)
        w.prim("B", refl)
        w.prim("B", tag)
        w.prim("B", line)
    return bytes(w.b), stamp


def encode_ouster(c, n_points):
    """Ouster layout: x y z f32 @0 4 8, intensity f32 @16, t u32 @20 [ns], ring u16 @26."""
    stamp = T0_NS + 100000000 * c + 20000000
    w = Cdr()
    w.header(stamp, "os_sensor")
    w.prim("I", 1)  # height
    w.prim("I", n_points)  # width
    fields = [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("intensity", 16, 7), ("t", 20, 6),
              ("ring", 26, 4)]
    w.prim("I", len(fields))
    for name, offset, datatype in fields:
        w.string(name)
        w.prim("I", offset)
        w.prim("B", datatype)
        w.prim("I", 1)
    w.prim("B", 0)  # is_bigendian
    w.prim("I", 48)  # point_step
    w.prim("I", 48 * n_points)  # row_step
    data = bytearray(48 * n_points)
    for k in range(n_points):
        struct.pack_into("<fff", data, 48 * k, 0.5 * k, -1.0, 2.0)
        struct.pack_into("<f", data, 48 * k + 16, float(k % 50))
        struct.pack_into("<I", data, 48 * k + 20, 100000 * k)
        struct.pack_into("<H", data, 48 * k + 26, k % 16)
    w.prim("I", len(data))
    w.b += data
    w.prim("B", 1)  # is_dense
    return bytes(w.b), stamp


def encode_pose(p):
    stamp = T0_NS + 100000000 * p
    w = Cdr()
    w.header(stamp, "world")
    for v in (1.0 * p, 2.0 * p, 0.5):
        w.prim("d", v)
    for v in (0.0, 0.0, 0.6, 0.8):
        w.prim("d", v)
    return bytes(w.b), stamp


def synth_messages():
    """(topic, type, [(time_ns, payload)]) of the synthetic recording, in recording order."""
    imu = [(imu_values(i)[0], encode_imu(i)) for i in range(60)]
    livox = [encode_livox(s, 50) for s in range(3)]
    ouster = [encode_ouster(c, 40) for c in range(2)]
    poses = [encode_pose(p) for p in range(3)]
    topics = [("/livox/imu", "sensor_msgs/msg/Imu", imu),
              ("/livox/lidar", "livox_ros_driver2/msg/CustomMsg", [(t, b) for b, t in livox]),
              ("/points", "sensor_msgs/msg/PointCloud2", [(t, b) for b, t in ouster]),
              ("/ground_truth", "geometry_msgs/msg/PoseStamped", [(t, b) for b, t in poses])]
    order = []
    for tid, (_, _, msgs) in enumerate(topics):
        for t, b in msgs:
            order.append((t, tid, b))
    order.sort(key=lambda m: m[0])  # stable: equal stamps keep topic order
    return topics, order

# ---- rosbag2 SQLite storage ------------------------------------------------------------------


def write_db3(path, topics, messages):
    """topics: [(name, type)]; messages: [(time_ns, topic_index, payload)] in recording order."""
    if os.path.exists(path):
        os.remove(path)
    db = sqlite3.connect(path)
    db.executescript("""
        CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);
        CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,
                              metadata TEXT NOT NULL);
        CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,
                            serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL,
                            type_description_hash TEXT NOT NULL);
        CREATE TABLE message_definitions(id INTEGER PRIMARY KEY,topic_type TEXT NOT NULL,
                                         encoding TEXT NOT NULL,
                                         encoded_message_definition TEXT NOT NULL,
                                         type_description_hash TEXT NOT NULL);
        CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,
                              timestamp INTEGER NOT NULL,data BLOB NOT NULL);
        CREATE INDEX timestamp_idx ON messages (timestamp ASC);
    """)
    db.execute("INSERT INTO schema VALUES (4, 'jazzy')")
    for i, (name, typ) in enumerate(topics):
        db.execute("INSERT INTO topics VALUES (?, ?, ?, 'cdr', '', '')", (i + 1, name, typ))
    db.executemany("INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)",
                   [(tid + 1, t, b) for t, tid, b in messages])
    db.commit()
    db.close()


def write_metadata(folder, db3_name, topics, messages):
    counts = [0] * len(topics)
    for _, tid, _ in messages:
        counts[tid] += 1
    start = min(t for t, _, _ in messages) if messages else 0
    end = max(t for t, _, _ in messages) if messages else 0
    lines = ["rosbag2_bagfile_information:", "  version: 5", "  storage_identifier: sqlite3",
             "  duration:", "    nanoseconds: %d" % (end - start), "  starting_time:",
             "    nanoseconds_since_epoch: %d" % start, "  message_count: %d" % len(messages),
             "  topics_with_message_count:"]
    for (name, typ), n in zip(topics, counts):
        lines += ["    - topic_metadata:", "        name: %s" % name, "        type: %s" % typ,
                  "        serialization_format: cdr", "        offered_qos_profiles: ''",
                  "      message_count: %d" % n]
    lines += ["  compression_format: ''", "  compression_mode: ''", "  relative_file_paths:",
              "    - %s" % db3_name]
    with open(os.path.join(folder, "metadata.yaml"), "w") as f:
        f.write("\n".join(lines) + "\n")

# ---- MCAP ------------------------------------------------------------------------------------


def rec(op, content):
    return struct.pack("<BQ", op, len(content)) + content


def mstr(s):
    b = s.encode()
    return struct.pack("<I", len(b)) + b


def write_mcap(path, topics, messages, chunked=True, chunk_bytes=1 << 16):
    out = bytearray(MCAP_MAGIC)
    out += rec(0x01, mstr("ros2") + mstr("ros2_bag_tool.py"))
    for i, (name, typ) in enumerate(topics):
        text = b"# schema text is not needed by readers of CDR\n"
        out += rec(0x03, struct.pack("<H", i + 1) + mstr(typ) + mstr("ros2msg") +
                   struct.pack("<I", len(text)) + text)
        out += rec(0x04, struct.pack("<HH", i, i + 1) + mstr(name) + mstr("cdr") +
                   struct.pack("<I", 0))
    seq = [0] * len(topics)
    chunk = bytearray()
    times = []

    def flush():
        if not chunk:
            return b""
        body = struct.pack("<QQQI", min(times), max(times), len(chunk), zlib.crc32(chunk))
        body += mstr("") + struct.pack("<Q", len(chunk)) + chunk
        chunk.clear()
        times.clear()
        return rec(0x06, body)

    for t, tid, payload in messages:
        m = rec(0x05, struct.pack("<HIQQ", tid, seq[tid], t, t) + payload)
        seq[tid] += 1
        if not chunked:
            out += m
            continue
        chunk.extend(m)
        times.append(t)
        if len(chunk) >= chunk_bytes:
            out += flush()
    out += flush()
    out += rec(0x0F, struct.pack("<I", 0))  # DataEnd; no summary section
    out += rec(0x02, struct.pack("<QQI", 0, 0, 0))
    out += MCAP_MAGIC
    with open(path, "wb") as f:
        f.write(out)


def read_records(buf, pos, end):
    while pos < end:
        op, length = struct.unpack_from("<BQ", buf, pos)
        if pos + 9 + length > end:
            raise ValueError("record at byte %d runs past its section" % pos)
        yield op, buf[pos + 9:pos + 9 + length], pos
        pos += 9 + length


def read_mcap(path):
    """Schemas, channels, messages [(time, channel, payload)] in file order, and figures."""
    buf = open(path, "rb").read()
    if buf[:8] != MCAP_MAGIC or buf[-8:] != MCAP_MAGIC:
        raise ValueError("%s: MCAP magic missing at the start or end" % path)
    schemas, channels, messages = {}, {}, []
    info = {"chunks": 0, "crc_checked": 0, "stats": None, "summary": False, "footer_crc": None}

    def handle(op, c, inside_chunk):
        if op == 0x03:
            sid, = struct.unpack_from("<H", c, 0)
            n, = struct.unpack_from("<I", c, 2)
            name = c[6:6 + n].decode()
            p = 6 + n
            n, = struct.unpack_from("<I", c, p)
            enc = c[p + 4:p + 4 + n].decode()
            schemas[sid] = (name, enc)
        elif op == 0x04:
            cid, sid = struct.unpack_from("<HH", c, 0)
            n, = struct.unpack_from("<I", c, 4)
            topic = c[8:8 + n].decode()
            p = 8 + n
            n, = struct.unpack_from("<I", c, p)
            enc = c[p + 4:p + 4 + n].decode()
            channels[cid] = (topic, schemas.get(sid, ("", ""))[0], enc)
        elif op == 0x05:
            cid, _, log_time, _ = struct.unpack_from("<HIQQ", c, 0)
            messages.append((log_time, cid, bytes(c[22:])))
        elif op == 0x06 and not inside_chunk:
            start, end, usize, crc = struct.unpack_from("<QQQI", c, 0)
            n, = struct.unpack_from("<I", c, 28)
            compression = c[32:32 + n].decode()
            p = 32 + n
            rsize, = struct.unpack_from("<Q", c, p)
            records = c[p + 8:p + 8 + rsize]
            if compression != "":
                raise ValueError("compressed chunk ('%s'): this tool reads uncompressed ones" %
                                 compression)
            if len(records) != usize:
                raise ValueError("chunk size mismatch")
            if crc != 0:
                if zlib.crc32(records) != crc:
                    raise ValueError("chunk CRC mismatch")
                info["crc_checked"] += 1
            info["chunks"] += 1
            for op2, c2, _ in read_records(records, 0, len(records)):
                handle(op2, c2, True)

    data_end = None
    for op, c, pos in read_records(buf, 8, len(buf) - 8):
        if op == 0x0F:
            data_end = pos + 9 + len(c)
            break
        handle(op, c, False)
    footer_pos = len(buf) - 8 - 29
    op, length, summary_start, offsets_start, summary_crc = struct.unpack_from("<BQQQI", buf,
                                                                               footer_pos)
    if op != 0x02 or length != 20:
        raise ValueError("no footer record before the closing magic")
    if summary_start:
        info["summary"] = True
        if summary_crc:
            info["footer_crc"] = zlib.crc32(buf[summary_start:footer_pos + 25]) == summary_crc
        for op, c, _ in read_records(buf, summary_start, offsets_start or footer_pos):
            if op == 0x0B:
                count, = struct.unpack_from("<Q", c, 0)
                chunk_count, = struct.unpack_from("<I", c, 22)
                info["stats"] = (count, chunk_count)
    if data_end is None:
        raise ValueError("no DataEnd record")
    return schemas, channels, messages, info


def mcap2db3(src, folder):
    _, channels, messages, _ = read_mcap(src)
    ids = sorted(channels)
    index = {cid: i for i, cid in enumerate(ids)}
    topics = [(channels[c][0], channels[c][1]) for c in ids]
    rows = [(t, index[cid], b) for t, cid, b in messages]
    os.makedirs(folder, exist_ok=True)
    name = os.path.basename(os.path.normpath(folder)) + "_0.db3"
    write_db3(os.path.join(folder, name), topics, rows)
    write_metadata(folder, name, topics, rows)


def thin_custom_msg(data, keep):
    """The CustomMsg `data` with only its first `keep` points (point_num and length set)."""
    r = CdrIn(data)
    r.prim("i"), r.prim("I"), r.string()
    r.prim("Q")
    num_pos = r.p + ((4 - (r.p - 4) % 4) % 4)
    r.prim("I")
    for _ in range(4):
        r.prim("B")
    len_pos = r.p + ((4 - (r.p - 4) % 4) % 4)
    n = r.prim("I")
    keep = min(keep, n)
    for _ in range(keep):
        r.prim("I"), r.prim("f"), r.prim("f"), r.prim("f"), r.prim("B"), r.prim("B"), r.prim("B")
    out = bytearray(data[:r.p])
    struct.pack_into("<I", out, num_pos, keep)
    struct.pack_into("<I", out, len_pos, keep)
    return bytes(out)


def thin(src, dst, after_s, keep):
    schemas, channels, messages, _ = read_mcap(src)
    ids = sorted(channels)
    index = {cid: i for i, cid in enumerate(ids)}
    topics = [(channels[c][0], channels[c][1]) for c in ids]
    t0 = messages[0][0] if messages else 0
    rows = []
    thinned = 0
    for t, cid, b in messages:
        if channels[cid][1] == "livox_ros_driver2/msg/CustomMsg":
            r = CdrIn(b)
            stamp = r.prim("i") * 1000000000 + r.prim("I")
            if stamp - t0 > after_s * 1e9:
                b = thin_custom_msg(b, keep)
                thinned += 1
        rows.append((t, index[cid], b))
    write_mcap(dst, topics, rows)
    print("thinned", thinned)


def dump(path):
    _, channels, messages, info = read_mcap(path)
    counts = {}
    first = {}
    for t, cid, b in messages:
        counts[cid] = counts.get(cid, 0) + 1
        first.setdefault(cid, b)
    for cid in sorted(channels):
        topic, typ, enc = channels[cid]
        print("channel", topic, typ, enc, counts.get(cid, 0))
    print("messages", len(messages), "chunks", info["chunks"], "crc_checked", info["crc_checked"])
    print("summary", info["summary"], "footer_crc_ok", info["footer_crc"], "stats", info["stats"])
    times = [t for t, _, _ in messages]
    print("time_ordered", all(a <= b for a, b in zip(times, times[1:])))
    for cid in sorted(channels):
        topic, typ, _ = channels[cid]
        if cid not in first:
            continue
        r = CdrIn(first[cid])
        if typ == "sensor_msgs/msg/Imu":
            sec, nsec, frame = r.prim("i"), r.prim("I"), r.string()
            v = [r.prim("d") for _ in range(37)]
            print("imu", sec, nsec, frame, repr(v[13]), repr(v[14]), repr(v[15]), repr(v[25]),
                  repr(v[26]), repr(v[27]))
        elif typ == "livox_ros_driver2/msg/CustomMsg":
            sec, nsec, frame = r.prim("i"), r.prim("I"), r.string()
            timebase, point_num = r.prim("Q"), r.prim("I")
            for _ in range(4):
                r.prim("B")
            n = r.prim("I")
            pts = []
            for _ in range(min(n, 2)):
                pts.append((r.prim("I"), r.prim("f"), r.prim("f"), r.prim("f"), r.prim("B"),
                            r.prim("B"), r.prim("B")))
            p = pts[-1]
            print("livox", sec, nsec, frame, timebase, point_num, n, p[0], repr(p[1]), repr(p[2]),
                  repr(p[3]), p[4], p[5], p[6])
        elif typ == "geometry_msgs/msg/PoseStamped":
            sec, nsec, frame = r.prim("i"), r.prim("I"), r.string()
            v = [r.prim("d") for _ in range(7)]
            print("pose", sec, nsec, frame, " ".join(repr(x) for x in v))
        elif typ == "nav_msgs/msg/Odometry":
            sec, nsec, frame = r.prim("i"), r.prim("I"), r.string()
            child = r.string()
            v = [r.prim("d") for _ in range(7 + 36 + 6 + 36)]
            print("odometry", topic, sec, nsec, frame, child, " ".join(repr(x) for x in v[:7]),
                  "rest", len(r.b) - r.p)
        elif typ == "tf2_msgs/msg/TFMessage":
            n = r.prim("I")
            out = []
            for _ in range(n):
                r.prim("i"), r.prim("I")
                parent = r.string()
                child = r.string()
                v = [r.prim("d") for _ in range(7)]
                out.append("%s>%s:%s" % (parent, child, ",".join(repr(x) for x in v)))
            print("tf", topic, n, " ".join(out), "rest", len(r.b) - r.p)
        elif typ == "nav_msgs/msg/Path":
            r.prim("i"), r.prim("I")
            frame = r.string()
            n = r.prim("I")
            last = None
            for _ in range(n):
                sec, nsec, pframe = r.prim("i"), r.prim("I"), r.string()
                last = (sec, nsec, pframe, [r.prim("d") for _ in range(7)])
            print("path", topic, frame, n, last[0], last[1], last[2],
                  " ".join(repr(x) for x in last[3]), "rest", len(r.b) - r.p)
        elif typ == "sensor_msgs/msg/PointCloud2":
            r.prim("i"), r.prim("I")
            frame = r.string()
            height, width = r.prim("I"), r.prim("I")
            names = []
            for _ in range(r.prim("I")):
                names.append("%s@%d:%d" % (r.string(), r.prim("I"), r.prim("B")))
                r.prim("I")
            big, step, row = r.prim("B"), r.prim("I"), r.prim("I")
            n = r.prim("I")
            data = r.b[r.p:r.p + n]
            r.p += n
            dense = r.prim("B")
            first = struct.unpack_from("<fff", data, 0) if n >= 12 else ()
            print("cloud", topic, frame, height, width, ",".join(names), big, step, row, n, dense,
                  " ".join(repr(x) for x in first), "rest", len(r.b) - r.p)


def main(argv):
    if len(argv) >= 3 and argv[1] == "synth":
        topics, order = synth_messages()
        names = [(n, t) for n, t, _ in topics]
        if "--db3" in argv:
            write_db3(argv[2], names, order)
        else:
            chunk_bytes = 1 << 16
            if "--chunk-bytes" in argv:
                chunk_bytes = int(argv[argv.index("--chunk-bytes") + 1])
            write_mcap(argv[2], names, order, chunked="--unchunked" not in argv,
                       chunk_bytes=chunk_bytes)
    elif len(argv) == 4 and argv[1] == "mcap2db3":
        mcap2db3(argv[2], argv[3])
    elif len(argv) == 6 and argv[1] == "thin":
        thin(argv[2], argv[3], float(argv[4]), int(argv[5]))
    elif len(argv) == 3 and argv[1] == "dump":
        dump(argv[2])
    else:
        sys.stderr.write(__doc__)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
