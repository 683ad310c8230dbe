#!/usr/bin/env python3
"""Independent reader check: decodes bags written by holo's MCAP writer with the PyPI packages
`mcap` and `mcap-ros2-support` and checks field values against the formulas of
tests/bag/bag_sample.cpp. Exits non-zero on the first mismatch (or if a package is missing).

usage: check_bag.py BAG_SAMPLE_EXE WORK_DIR [VIA_RINGS]
With VIA_RINGS=1 one more bag is made by publishing the frames on real rings and recording them
with holo_bag_recorder; its log times are then the rings' publish times, not a formula.
"""
import os
import struct
import subprocess
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

FRAMES, W, H = 10, 8, 6


def stamp_ns(i):
    return 1_000_000_000 * (100 + i) + 1234 * i


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def check_bag(path, via_rings=False):
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        check(summary is not None and summary.statistics is not None, "summary with statistics")
        topics = {c.topic: c for c in summary.channels.values()}
        for t in ["/cam0/rgbd", "/cam0/rgbd/color", "/cam0/rgbd/depth", "/cam0/rgbd/camera_info",
                  "/merger/cloud", "/merger/cloud/points", "/demo/blob", "/eye0/position"]:
            check(t in topics, f"channel {t}")
        check(topics["/cam0/rgbd/color"].message_encoding == "cdr", "cdr encoding")
        check(summary.schemas[topics["/cam0/rgbd/color"].schema_id].name == "sensor_msgs/msg/Image",
              "Image schema")
        check(topics["/cam0/rgbd"].metadata.get("holo.type") == "holo/RgbdFrame", "raw channel type")
        check(reader.get_header().profile == "x-holo", "profile")
        check("offered_qos_profiles" in topics["/cam0/rgbd/depth"].metadata, "ros2 profile QoS key")
        counts = summary.statistics.channel_message_counts
        check(summary.statistics.message_count == FRAMES * (1 + 3 + 1 + 1 + 1 + 1),
              f"message count {summary.statistics.message_count}")
        check(counts[topics["/cam0/rgbd"].id] == FRAMES, "raw rgbd count")
        check(len(summary.chunk_indexes) >= (1 if via_rings else 2), "chunks")

        seen = {"color": 0, "depth": 0, "info": 0, "points": 0}
        last_log = {}
        ros_topics = ["/cam0/rgbd/color", "/cam0/rgbd/depth", "/cam0/rgbd/camera_info",
                      "/merger/cloud/points"]
        for schema, channel, message, msg in reader.iter_decoded_messages(topics=ros_topics):
            check(message.log_time >= last_log.get(channel.topic, 0), "log_time goes backwards")
            last_log[channel.topic] = message.log_time
            stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            if channel.topic == "/cam0/rgbd/color":
                i = seen["color"]
                check(msg.width == W and msg.height == H, f"color size {msg.width}x{msg.height}")
                check(msg.encoding == "rgb8", f"color encoding {msg.encoding}")
                check(msg.step == 3 * W, f"color step {msg.step}")
                check(msg.header.frame_id == "cam0", "color frame_id")
                check(stamp == stamp_ns(i), f"color stamp {stamp} != {stamp_ns(i)}")
                data = bytes(msg.data)
                for (u, v) in [(0, 0), (3, 2), (W - 1, H - 1)]:
                    px = data[(v * W + u) * 3:(v * W + u) * 3 + 3]
                    want = bytes([(u * 20 + i) % 256, (v * 30) % 256, (u + v + i) % 256])
                    check(px == want, f"frame {i} color({u},{v}) {px.hex()} != {want.hex()}")
                check(via_rings or message.log_time == stamp_ns(i) + 1000, "log_time")
                check(message.publish_time == stamp_ns(i), "publish_time is the capture stamp")
                seen["color"] += 1
            elif channel.topic == "/cam0/rgbd/depth":
                i = seen["depth"]
                check(msg.encoding == "32FC1" and msg.is_bigendian == 0, "depth encoding")
                check(stamp == stamp_ns(i), "depth stamp")
                depth = struct.unpack(f"<{W * H}f", bytes(msg.data))
                for (u, v) in [(0, 0), (5, 4)]:
                    want = struct.unpack("<f", struct.pack("<f", 0.5 + 0.25 * u + v + 0.01 * i))[0]
                    got = depth[v * W + u]
                    check(abs(got - want) < 1e-6, f"frame {i} depth({u},{v}) {got} != {want}")
                seen["depth"] += 1
            elif channel.topic == "/cam0/rgbd/camera_info":
                i = seen["info"]
                check(msg.width == W and msg.height == H, "camera_info size")
                check(msg.distortion_model == "plumb_bob" and len(msg.d) == 5, "distortion")
                check(list(msg.k) == [525.0 + i, 0.0, 3.5, 0.0, 526.0, 2.5, 0.0, 0.0, 1.0],
                      f"K {list(msg.k)}")
                seen["info"] += 1
            else:
                i = seen["points"]
                check(msg.header.frame_id == "world", "cloud frame_id")
                check(msg.width == 5 and msg.height == 1, "cloud size")
                names = [fl.name for fl in msg.fields]
                check(names[:4] == ["x", "y", "z", "rgb"], f"cloud fields {names}")
                check({"camera", "u", "v", "radius"} <= set(names), f"cloud fields {names}")
                off = {fl.name: fl.offset for fl in msg.fields}
                data = bytes(msg.data)
                k = 3
                p = data[k * msg.point_step:(k + 1) * msg.point_step]
                x, y, z = struct.unpack_from("<3f", p, off["x"])
                check(abs(x - (0.1 * k + i)) < 1e-5 and y == -k and z == 2.0, f"point {x} {y} {z}")
                b, g, r = p[off["rgb"]], p[off["rgb"] + 1], p[off["rgb"] + 2]
                check((r, g, b) == (10 * k, 20 * k, 30 * k), f"point rgb {(r, g, b)}")
                check(struct.unpack_from("<H", p, off["v"])[0] == 2 * k, "point v")
                check(p[off["camera"]] == k % 4, "point camera")
                seen["points"] += 1
        check(all(n == FRAMES for n in seen.values()), f"decoded counts {seen}")

        attachments = list(reader.iter_attachments())
        check(len(attachments) == 1 and attachments[0].name.endswith("calib.yaml"), "attachment")
        check(attachments[0].data == b"fx: 525\n", "attachment data")
        md = {m.name: m.metadata for m in reader.iter_metadata()}
        if via_rings:
            rec = md["holo.recording"]
            for t in ["cam0/rgbd", "merger/cloud", "demo/blob", "eye0/position"]:
                check(rec[t + ".recorded"] == str(FRAMES) and rec[t + ".missed"] == "0",
                      f"recording metadata {rec}")
        else:
            check("holo.sample" in md, "metadata")

    # The stream reader validates every CRC (chunks and data section) as it goes.
    from mcap.stream_reader import StreamReader
    with open(path, "rb") as f:
        n = sum(1 for _ in StreamReader(f, skip_magic=False, validate_crcs=True).records)
        check(n > 0, "stream records")


def main():
    exe, work = sys.argv[1], sys.argv[2]
    via_rings = len(sys.argv) > 3 and sys.argv[3] == "1"
    os.makedirs(work, exist_ok=True)
    runs = [(c, False) for c in ["zstd", "lz4", "none"]] + ([("lz4", True)] if via_rings else [])
    for comp, rings in runs:
        path = os.path.join(work, f"sample_{comp}{'_rings' if rings else ''}.mcap")
        args = [exe, path, "--compression", comp, "--frames", str(FRAMES),
                "--width", str(W), "--height", str(H)]
        subprocess.run(args + (["--via-rings", "1"] if rings else []), check=True)
        check_bag(path, rings)
        print(f"{path}: ok")
    if not via_rings:
        print("note: built without the ring runtime; the through-the-recorder bag was not checked")


if __name__ == "__main__":
    main()
