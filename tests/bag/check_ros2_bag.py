#!/usr/bin/env python3
"""Independent check of ros2-profile bags (docs/bag_format.md, "The ros2 profile") with the PyPI
packages `mcap` and `mcap-ros2-support`, reading with NO topic filter, as a ROS 2 tool would:
every message decodes, every channel is cdr/ros2msg (rosbag2 refuses a bag that mixes
serialization formats), unknown depth is NaN (REP 118), /tf_static holds the camera pose,
/tf the eye, and header stamps and log times are on the wall clock. Values follow the formulas of
tests/bag/bag_sample.cpp. Exits non-zero on the first mismatch.

usage: check_ros2_bag.py BAG_SAMPLE_EXE HOLO_BAG_EXE WORK_DIR
Bags checked:
  1. recorded by holo_bag_recorder with profile ros2 from real rings (bag_sample --via-rings 1),
  2. recorded by holo_bag_recorder with profile x-holo from real rings, then `holo bag export`,
  3. written directly (no holo.clock metadata: the export estimates the clock), then exported.
The QoS YAML is parsed with PyYAML (Debian's python3-yaml, seen through the venv's system site
packages), as rosbag2 parses it with yaml-cpp.
"""
import math
import os
import struct
import subprocess
import sys
import time

import yaml
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader
from mcap_ros2.decoder import DecoderFactory

FRAMES, W, H = 10, 8, 6
Y2024_NS = 1_704_067_200 * 1_000_000_000  # 2024-01-01T00:00:00Z


def stamp_ns(i):
    return 1_000_000_000 * (100 + i) + 1234 * i


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def rotate(q, v):
    """v rotated by the unit quaternion q = (x, y, z, w)."""
    x, y, z, w = q
    cx = (y * v[2] - z * v[1], z * v[0] - x * v[2], x * v[1] - y * v[0])
    ccx = (y * cx[2] - z * cx[1], z * cx[0] - x * cx[2], x * cx[1] - y * cx[0])
    return tuple(v[k] + 2 * w * cx[k] + 2 * ccx[k] for k in range(3))


def close(a, b, tol=1e-9):
    return all(abs(p - q) < tol for p, q in zip(a, b))


def ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def check_bag(path, recorded_live):
    """recorded_live: made by a recorder just now, so its log times are close to time.time()."""
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        check(reader.get_header().profile == "ros2", f"profile {reader.get_header().profile!r}")
        summary = reader.get_summary()
        check(summary is not None and summary.statistics is not None, "summary with statistics")
        topics = {c.topic: c for c in summary.channels.values()}
        want = {"/cam0/rgbd/color", "/cam0/rgbd/depth", "/cam0/rgbd/camera_info",
                "/merger/cloud/points", "/tf_static", "/tf"}
        check(set(topics) == want, f"channels {sorted(topics)} != {sorted(want)}")
        check({c.message_encoding for c in summary.channels.values()} == {"cdr"},
              "one serialization format, cdr")
        check({s.encoding for s in summary.schemas.values()} == {"ros2msg"}, "ros2msg schemas")
        check(summary.schemas[topics["/tf_static"].schema_id].name == "tf2_msgs/msg/TFMessage",
              "TFMessage schema")
        keys = {"history", "depth", "reliability", "durability", "deadline", "lifespan", "liveliness",
                "liveliness_lease_duration", "avoid_ros_namespace_conventions"}
        for c in summary.channels.values():
            qos = yaml.safe_load(c.metadata.get("offered_qos_profiles", ""))
            check(isinstance(qos, list) and len(qos) == 1 and set(qos[0]) == keys, f"{c.topic} QoS {qos!r}")
            check(qos[0]["reliability"] == 1 and qos[0]["deadline"] == {"sec": 0, "nsec": 0}, f"{c.topic} QoS")
            check(qos[0]["durability"] == (1 if c.topic == "/tf_static" else 2),
                  f"{c.topic}: durability {qos[0]['durability']} (transient local for /tf_static only)")

        seen = {t: 0 for t in want}
        offsets = set()  # wall stamp - bag_sample's monotonic stamp: one offset for everything
        statics = []
        eye_offsets = set()
        decoded = 0
        # No topic filter: every message of the file must decode.
        for schema, channel, message, msg in reader.iter_decoded_messages():
            decoded += 1
            t = channel.topic
            check(message.log_time >= Y2024_NS, f"{t}: log_time {message.log_time} before 2024")
            if recorded_live:
                check(abs(message.log_time / 1e9 - time.time()) < 600, f"{t}: log_time not now")
            if t in ("/tf_static", "/tf"):
                for tr in msg.transforms:
                    check(ns(tr.header.stamp) >= Y2024_NS, f"{t} stamp before 2024")
                    check(tr.header.frame_id == "world", f"{t} parent {tr.header.frame_id}")
            else:
                stamp = ns(msg.header.stamp)
                check(stamp >= Y2024_NS, f"{t}: header stamp {stamp} before 2024")
                offsets.add(stamp - stamp_ns(seen[t]))
                check(message.publish_time == stamp, f"{t}: publish_time is the header stamp")
            if t == "/cam0/rgbd/depth":
                i = seen[t]
                check(msg.encoding == "32FC1" and msg.step == 4 * W, "depth encoding")
                d = struct.unpack(f"<{W * H}f", bytes(msg.data))
                want0 = struct.unpack("<f", struct.pack("<f", 0.5 + 0.01 * i))[0]
                check(abs(d[0] - want0) < 1e-6, f"depth(0,0) {d[0]} != {want0}")
                for v in range(H):
                    got = d[v * W + W - 1]
                    if v % 2 == 0:
                        check(math.isnan(got), f"frame {i}: unknown depth ({W - 1},{v}) is {got}, not NaN")
                    else:
                        check(got == -math.inf, f"frame {i}: too close ({W - 1},{v}) is {got}, not -inf")
                check(sum(math.isnan(x) for x in d) == (H + 1) // 2, "only unknown depth is NaN")
            elif t == "/cam0/rgbd/color":
                check(msg.encoding == "rgb8" and msg.header.frame_id == "cam0", "color")
            elif t == "/cam0/rgbd/camera_info":
                check(msg.k[0] == 525.0 + seen[t] and msg.header.frame_id == "cam0", "camera_info K")
            elif t == "/merger/cloud/points":
                check(msg.width == 5 and msg.header.frame_id == "world", "cloud")
            elif t == "/tf_static":
                check(len(msg.transforms) == 1, "one camera in /tf_static")
                statics.append(msg.transforms[0])
            elif t == "/tf":
                i = seen[t]
                check(len(msg.transforms) == 1, "one eye")
                tr = msg.transforms[0]
                check(tr.child_frame_id == "eye0", f"eye frame {tr.child_frame_id}")
                p = tr.transform.translation
                check(close((p.x, p.y, p.z), (0.1 * i, 0.2, 1.5), 1e-6), f"eye {p}")
                eye_offsets.add(ns(tr.header.stamp) - stamp_ns(i))
            seen[t] += 1
        check(decoded == summary.statistics.message_count,
              f"decoded {decoded} of {summary.statistics.message_count} messages")
        check(len(offsets) == 1, f"stamps shifted by one offset, got {sorted(offsets)}")
        check(eye_offsets == offsets, f"/tf stamps on the images' clock: {eye_offsets} vs {offsets}")
        for t in want - {"/tf_static"}:
            check(seen[t] == FRAMES, f"{t}: {seen[t]} messages, want {FRAMES}")
        # The pose is written once, and again when it changes (frame 5: a recalibration).
        check(len(statics) == 2, f"/tf_static messages {len(statics)}")
        for tr, x in zip(statics, (0.8, 0.9)):
            check(tr.child_frame_id == "cam0", f"camera frame {tr.child_frame_id}")
            p, q = tr.transform.translation, tr.transform.rotation
            check(close((p.x, p.y, p.z), (x, 0.0, 0.25)), f"camera position {p}")
            qq = (q.x, q.y, q.z, q.w)
            check(abs(sum(c * c for c in qq) - 1) < 1e-9, "unit quaternion")
            check(close(rotate(qq, (0, 0, 1)), (-1, 0, 0)), "optical axis z_cam -> -x")
            check(close(rotate(qq, (1, 0, 0)), (0, 1, 0)), "x_cam -> +y")
            check(close(rotate(qq, (0, 1, 0)), (0, 0, -1)), "y_cam -> -z")
        md = {m.name: m.metadata for m in reader.iter_metadata()}
        offset = offsets.pop()
        if "holo.clock" in md and "holo.export" not in md:  # recorded as ros2
            check(int(md["holo.clock"]["realtime_minus_monotonic_ns"]) == offset, "offset = holo.clock")
            rec = md["holo.recording"]
            check(rec["profile"] == "ros2", "recording profile")
            check(rec["cam0/rgbd.nan_pixels"] == str(FRAMES * ((H + 1) // 2)), f"nan_pixels {rec}")
            check(rec["demo/blob.no_ros_type"] == str(FRAMES), "blob left out and counted")
        else:
            check(int(md["holo.export"]["realtime_minus_monotonic_ns"]) == offset, "offset = holo.export")
    with open(path, "rb") as f:  # every CRC (chunks and data section)
        check(sum(1 for _ in StreamReader(f, skip_magic=False, validate_crcs=True).records) > 0,
              "stream records")


def main():
    sample, holo_bag, work = sys.argv[1:4]
    os.makedirs(work, exist_ok=True)
    pid = os.getpid()
    p = lambda name: os.path.join(work, f"{name}_{pid}.mcap")

    def run(args, want_rc=0):
        r = subprocess.run(args, capture_output=True, text=True, timeout=120)
        sys.stdout.write(r.stdout)
        sys.stderr.write(r.stderr)
        check(r.returncode == want_rc, f"{args[:3]}: exit {r.returncode}, want {want_rc}")
        return r.stdout

    base = [sample, "--frames", str(FRAMES), "--width", str(W), "--height", str(H)]
    run([sample, p("rec_ros2")] + base[1:] + ["--via-rings", "1", "--profile", "ros2"])
    check_bag(p("rec_ros2"), True)
    print(f"{p('rec_ros2')}: recorded with profile ros2: ok")

    run([sample, p("rec_xholo")] + base[1:] + ["--via-rings", "1", "--compression", "lz4"])
    out = run([holo_bag, "export", p("rec_xholo"), p("rec_export")])
    check("recorded (the bag's holo.clock metadata)" in out, "export used the recorded clock")
    check_bag(p("rec_export"), True)
    print(f"{p('rec_export')}: exported from an x-holo recording: ok")

    run([sample, p("direct")] + base[1:])
    out = run([holo_bag, "export", p("direct"), p("direct_export"), "--compression", "none"])
    check("estimated" in out, "export says the clock was estimated")
    check_bag(p("direct_export"), False)
    print(f"{p('direct_export')}: exported from a bag without holo.clock: ok")

    run([holo_bag, "export", p("rec_ros2"), p("again")], want_rc=1)  # nothing raw to export
    run([holo_bag, "export", p("direct")], want_rc=2)
    for name in ["rec_ros2", "rec_xholo", "rec_export", "direct", "direct_export"]:
        os.remove(p(name))


if __name__ == "__main__":
    main()
