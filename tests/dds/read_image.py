#!/usr/bin/env python3
"""An independent DDS reader of the bridge's camera topics: the Python `cyclonedds` package (its own
libddsc, from PyPI), with ROS 2's type definitions written out here from the .msg files, not from
this project's code. It subscribes to rt/<topic>/color, rt/<topic>/depth (sensor_msgs/Image) and
rt/<topic>/camera_info (sensor_msgs/CameraInfo) with ROS 2's sensor data QoS, waits for one sample
of each that share a stamp, and writes what it decoded into --out:

  result.txt   key=value lines: <part>.width, .height, .encoding, .step, .is_bigendian,
               .frame_id, .sec, .nanosec, .bytes; camera_info.k0 (fx) .. and d0
  color.bin, depth.bin   the data arrays as received

Exit 0 when all three arrived before --timeout, 1 otherwise (what it got is printed).
The Cyclone configuration comes from CYCLONEDDS_URI (the test passes configs/dds/loopback.xml).
"""
import argparse
import os
import sys
import time
from dataclasses import dataclass

from cyclonedds.qos import Qos, Policy
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import array, float64, int32, sequence, uint8, uint32
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@dataclass
class Image(IdlStruct, typename="sensor_msgs::msg::dds_::Image_"):
    header: Header
    height: uint32
    width: uint32
    encoding: str
    is_bigendian: uint8
    step: uint32
    data: sequence[uint8]


@dataclass
class RegionOfInterest(IdlStruct, typename="sensor_msgs::msg::dds_::RegionOfInterest_"):
    x_offset: uint32
    y_offset: uint32
    height: uint32
    width: uint32
    do_rectify: bool


@dataclass
class CameraInfo(IdlStruct, typename="sensor_msgs::msg::dds_::CameraInfo_"):
    header: Header
    height: uint32
    width: uint32
    distortion_model: str
    d: sequence[float64]
    k: array[float64, 9]
    r: array[float64, 9]
    p: array[float64, 12]
    binning_x: uint32
    binning_y: uint32
    roi: RegionOfInterest


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--topic", required=True, help="ring topic, e.g. cam0/rgbd")
    ap.add_argument("--out", required=True)
    ap.add_argument("--timeout", type=float, default=30.0)
    a = ap.parse_args()
    if "CYCLONEDDS_URI" not in os.environ:
        print("CYCLONEDDS_URI is not set: refusing to use Cyclone's default interfaces", file=sys.stderr)
        return 2

    # rclcpp's rmw_qos_profile_sensor_data: best effort, keep last 5, volatile.
    qos = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(5), Policy.Durability.Volatile)
    dp = DomainParticipant(a.domain)
    readers = {
        "color": DataReader(dp, Topic(dp, f"rt/{a.topic}/color", Image), qos=qos),
        "depth": DataReader(dp, Topic(dp, f"rt/{a.topic}/depth", Image), qos=qos),
        "camera_info": DataReader(dp, Topic(dp, f"rt/{a.topic}/camera_info", CameraInfo), qos=qos),
    }
    got = {}  # part -> {stamp: sample}
    deadline = time.monotonic() + a.timeout
    frame = None
    while time.monotonic() < deadline and frame is None:
        for part, r in readers.items():
            for s in r.take(N=16):
                stamp = (s.header.stamp.sec, s.header.stamp.nanosec)
                got.setdefault(part, {})[stamp] = s
        common = set.intersection(*(set(got.get(p, {})) for p in readers))
        if common:
            frame = {p: got[p][min(common)] for p in readers}
        else:
            time.sleep(0.005)
    if frame is None:
        print("timeout; received per part:", {p: len(v) for p, v in got.items()}, file=sys.stderr)
        return 1

    os.makedirs(a.out, exist_ok=True)
    lines = []
    for part in ("color", "depth"):
        m = frame[part]
        data = bytes(m.data)
        with open(os.path.join(a.out, part + ".bin"), "wb") as f:
            f.write(data)
        lines += [f"{part}.width={m.width}", f"{part}.height={m.height}", f"{part}.encoding={m.encoding}",
                  f"{part}.step={m.step}", f"{part}.is_bigendian={m.is_bigendian}",
                  f"{part}.frame_id={m.header.frame_id}", f"{part}.sec={m.header.stamp.sec}",
                  f"{part}.nanosec={m.header.stamp.nanosec}", f"{part}.bytes={len(data)}"]
    ci = frame["camera_info"]
    lines += [f"camera_info.width={ci.width}", f"camera_info.height={ci.height}",
              f"camera_info.distortion_model={ci.distortion_model}", f"camera_info.k0={ci.k[0]!r}",
              f"camera_info.k2={ci.k[2]!r}", f"camera_info.k4={ci.k[4]!r}", f"camera_info.d0={ci.d[0]!r}"]
    with open(os.path.join(a.out, "result.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
