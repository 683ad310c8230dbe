#!/usr/bin/env bash
# Installs everything HoloPyramid builds, runs and tests with, on Debian 12, as root.
# Idempotent: apt-get and pip skip what is already there.
set -euo pipefail
cd "$(dirname "$0")/.."

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends \
  build-essential cmake ninja-build pkg-config git ca-certificates \
  libopencv-dev libopencv-contrib-dev opencv-data opencv-doc \
  libpcl-dev libembree-dev libglfw3-dev libglm-dev libusb-1.0-0-dev libopenexr-dev \
  libflann-dev libyaml-cpp-dev libgtest-dev libgmock-dev libbenchmark-dev \
  liblz4-dev libzstd-dev libassimp-dev libtinyobjloader-dev libfmt-dev libeigen3-dev libtbb-dev \
  libgl-dev libdeflate-dev zlib1g-dev clang libclang-rt-14-dev \
  python3 python3-venv python3-matplotlib python3-numpy python3-yaml \
  xvfb xauth libgl1-mesa-dri mesa-utils umockdev libumockdev-dev graphviz
$SUDO apt-get install -y -q --no-install-recommends cyclonedds-dev cyclonedds-tools
# nodes/foxglove_bridge: the WebSocket server (websocketpp, Boost.Asio) and JSON.
$SUDO apt-get install -y -q --no-install-recommends libwebsocketpp-dev libboost-system-dev libjsoncpp-dev
# shared/cli: argument parsing of every holo verb.
$SUDO apt-get install -y -q --no-install-recommends libcli11-dev

# Independent readers for the bag tests (Debian 12 refuses system-wide pip installs).
if [ ! -x .venv/bin/python ]; then
  /usr/bin/python3 -m venv --system-site-packages .venv
fi
.venv/bin/pip install -q --disable-pip-version-check mcap mcap-ros2-support
# The independent DDS reader of tests/dds (bundles its own libddsc; talks to the bridge over loopback).
.venv/bin/pip install -q --disable-pip-version-check cyclonedds==11.0.1
# The independent Foxglove WebSocket client of tests/foxglove.
.venv/bin/pip install -q --disable-pip-version-check websockets==17.4
