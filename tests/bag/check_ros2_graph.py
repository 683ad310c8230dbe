#!/usr/bin/env python3
"""A real graph recorded in both profiles at once (tests/bag/ros2_graph.yaml: camera_driver with
a synthetic exhibit camera, live rendering, and two lockstep bag_recorders), read with the PyPI
`mcap` and `mcap-ros2-support` packages:
  - the ros2 bag: profile ros2, only cdr channels, every message decodes with NO topic filter;
  - its depth is NaN exactly where the same frame's x-holo depth is 0 (unknown), and bit for bit
    the same elsewhere (measurements and the -inf of too close);
  - /tf_static holds the camera's pose as the driver put it in the frame's CameraInfo
    (world_from_camera, read from the x-holo bag's raw slot);
  - header stamps are the x-holo stamps plus the recorder's holo.clock offset: wall clock, now;
  - `holo bag export` of the x-holo bag gives the same messages.

usage: check_ros2_graph.py HOLO_LAUNCH HOLO_BAG HOLO_TOPIC SOURCE_DIR WORK_DIR
The camera idles after its frames: once `holo topic list` shows them all published, the launch
gets SIGTERM (after a grace for the lockstep recorders to take the last one), and both
recordings' holo.recording metadata must count every frame.
"""
import math
import os
import signal
import struct
import subprocess
import sys
import time

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

CAMERA = 2
FRAMES = 4  # exhibit frames after one background frame (ros2_graph.yaml)
TOPIC = "/g/rgbd"


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def rotate(q, v):
    x, y, z, w = q
    cx = (y * v[2] - z * v[1], z * v[0] - x * v[2], x * v[1] - y * v[0])
    ccx = (y * cx[2] - z * cx[1], z * cx[0] - x * cx[2], x * cx[1] - y * cx[0])
    return tuple(v[k] + 2 * w * cx[k] + 2 * ccx[k] for k in range(3))


def read_xholo(path):
    """seq -> (world_from_camera column-major, mirror depth floats, mirror stamp, width)."""
    frames = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        check(reader.get_header().profile == "x-holo", "x-holo profile")
        for schema, channel, message in reader.iter_messages(topics=[TOPIC]):
            # RgbdFrame: Header (48 bytes), then CameraInfo, whose world_from_camera is at 80.
            pose = struct.unpack_from("<16d", message.data, 48 + 80)
            frames.setdefault(message.sequence, {})["pose"] = pose
        for schema, channel, message, msg in reader.iter_decoded_messages(topics=[TOPIC + "/depth"]):
            frames.setdefault(message.sequence, {})["depth"] = (bytes(msg.data), msg.width, msg.step)
            frames[message.sequence]["stamp"] = ns(msg.header.stamp)
        md = {m.name: m.metadata for m in reader.iter_metadata()}
    return frames, md


def read_ros2(path):
    out = {"depth": {}, "static": [], "topics": {}, "decoded": 0}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        check(reader.get_header().profile == "ros2", f"{path}: profile")
        summary = reader.get_summary()
        check({c.message_encoding for c in summary.channels.values()} == {"cdr"}, "only cdr channels")
        check({s.encoding for s in summary.schemas.values()} == {"ros2msg"}, "only ros2msg schemas")
        out["topics"] = sorted(c.topic for c in summary.channels.values())
        for schema, channel, message, msg in reader.iter_decoded_messages():  # no topic filter
            out["decoded"] += 1
            check(abs(message.log_time / 1e9 - time.time()) < 900, f"{channel.topic}: log_time is not now")
            if channel.topic == "/tf_static":
                out["static"].append(msg.transforms)
                continue
            stamp = ns(msg.header.stamp)
            check(abs(stamp / 1e9 - time.time()) < 900, f"{channel.topic}: stamp {stamp} is not now")
            if channel.topic == TOPIC + "/depth":
                out["depth"][message.sequence] = (bytes(msg.data), stamp)
        check(out["decoded"] == summary.statistics.message_count,
              f"decoded {out['decoded']} of {summary.statistics.message_count}")
        out["md"] = {m.name: m.metadata for m in reader.iter_metadata()}
    return out


def compare(xholo, ros2, offset):
    common = sorted(set(xholo) & set(ros2["depth"]))
    check(len(common) >= 3, f"frames in both bags: {common}")
    unknown = total = 0
    for seq in common:
        x = xholo[seq]
        data, width, step = x["depth"]
        rdata, rstamp = ros2["depth"][seq]
        check(len(rdata) == len(data), "depth sizes")
        check(rstamp == x["stamp"] + offset, f"frame {seq}: stamp {rstamp} != {x['stamp']} + {offset}")
        n = len(data) // 4
        a = struct.unpack(f"<{n}f", data)
        b = struct.unpack(f"<{n}f", rdata)
        for k in range(n):
            if (k * 4) % step >= width * 4:
                continue  # row padding
            total += 1
            if a[k] == 0.0:
                unknown += 1
                check(math.isnan(b[k]), f"frame {seq} px {k}: unknown depth is {b[k]}, not NaN")
            else:
                check(data[4 * k:4 * k + 4] == rdata[4 * k:4 * k + 4], f"frame {seq} px {k}: {a[k]} != {b[k]}")
    check(unknown > 0, "the synthetic camera has unknown depth somewhere")
    print(f"  {len(common)} frames compared: {unknown} of {total} depth pixels unknown "
          f"({100.0 * unknown / total:.1f} %), all NaN; the rest bit-identical")
    # The camera's pose: the last /tf_static message holds every camera.
    check(ros2["static"], "/tf_static present")
    last = ros2["static"][-1]
    cams = [t for t in last if t.child_frame_id == f"cam{CAMERA}"]
    check(len(cams) == 1 and cams[0].header.frame_id == "world", f"/tf_static {last}")
    tr = cams[0].transform
    pose = xholo[common[-1]]["pose"]
    m = lambda r, c: pose[c * 4 + r]
    t = (tr.translation.x, tr.translation.y, tr.translation.z)
    check(all(abs(t[r] - m(r, 3)) < 1e-12 for r in range(3)), f"camera position {t}")
    q = (tr.rotation.x, tr.rotation.y, tr.rotation.z, tr.rotation.w)
    for c in range(3):
        e = tuple(1.0 if k == c else 0.0 for k in range(3))
        v = rotate(q, e)
        # A calibrated pose is orthonormal to about 1e-7 (it went through YAML), so the rotation
        # of the nearest unit quaternion matches it to that, not to double precision.
        check(all(abs(v[r] - m(r, c)) < 1e-6 for r in range(3)), f"camera axis {c}: {v}")
    print(f"  /tf_static world -> cam{CAMERA}: t = {t}, q = {q}")


def main():
    launch, holo_bag, holo_topic, src, work = sys.argv[1:6]
    os.makedirs(work, exist_ok=True)
    tag = f"r2g{os.getpid()}"
    xh, r2, ex = (os.path.join(work, f"{tag}_{n}.mcap") for n in ("xholo", "ros2", "export"))
    log_path = os.path.join(work, f"{tag}.log")
    with open(log_path, "w") as log:
        proc = subprocess.Popen([launch, os.path.join(src, "tests/bag/ros2_graph.yaml"),
                                 "exhibit:=" + os.path.join(src, "configs/exhibits/gallery.yaml"),
                                 f"camera:={CAMERA}", f"frames:={FRAMES}", "xholo:=" + xh, "ros2:=" + r2,
                                 "--name", tag, "--prefix", tag, "--socket", f"/tmp/{tag}.sock",
                                 "--duration", "200", "--stop-timeout", "10"],
                                stdout=log, stderr=subprocess.STDOUT)
    try:
        published, deadline = 0, time.time() + 180
        while published < 1 + FRAMES and time.time() < deadline and proc.poll() is None:
            time.sleep(0.5)
            out = subprocess.run([holo_topic, "list", "--prefix", tag], capture_output=True, text=True,
                                 timeout=30).stdout
            col = None  # found by the header's name, not by position
            for line in out.splitlines():
                cols = line.split()
                if "PUBLISHED" in cols:
                    col = cols.index("PUBLISHED")
                elif col is not None and cols and cols[0] == TOPIC[1:]:
                    published = int(cols[col])
        check(published == 1 + FRAMES, f"the camera published {published} of {1 + FRAMES} frames")
        time.sleep(5)  # the lockstep recorders take the last frame
        proc.send_signal(signal.SIGTERM)
        rc = proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    if rc != 0:
        sys.stdout.write(open(log_path).read())
    check(rc == 0, f"holo launch exited {rc}")

    xholo, md = read_xholo(xh)
    offset = int(md["holo.clock"]["realtime_minus_monotonic_ns"])
    ros2 = read_ros2(r2)
    for m in (md, ros2["md"]):
        rec = m["holo.recording"]
        check(rec["g/rgbd.recorded"] == str(1 + FRAMES) and rec["g/rgbd.missed"] == "0", f"recorded {rec}")
    check(len(xholo) == 1 + FRAMES and len(ros2["depth"]) == 1 + FRAMES, "every frame in both bags")
    check(ros2["topics"] == [TOPIC + "/camera_info", TOPIC + "/color", TOPIC + "/depth", "/tf_static"],
          f"channels {ros2['topics']}")
    rec_offset = int(ros2["md"]["holo.clock"]["realtime_minus_monotonic_ns"])
    print(f"{r2}: recorded with profile ros2")
    compare(xholo, ros2, rec_offset)
    # Two recorders read the clocks microseconds apart: the same offset to well within a ms.
    check(abs(rec_offset - offset) < 5_000_000, f"clock offsets {rec_offset} vs {offset}")

    e = subprocess.run([holo_bag, "export", xh, ex], capture_output=True, text=True, timeout=120)
    sys.stdout.write(e.stdout + e.stderr)
    check(e.returncode == 0, f"holo bag export exited {e.returncode}")
    exported = read_ros2(ex)
    check(exported["topics"] == ros2["topics"], "export has the recorded ros2 bag's channels")
    print(f"{ex}: exported from the x-holo recording")
    compare(xholo, exported, offset)
    for p in (xh, r2, ex, log_path):
        os.remove(p)
    print("ok")


if __name__ == "__main__":
    main()
