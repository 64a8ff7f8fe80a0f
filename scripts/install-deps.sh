#!/usr/bin/env bash
# Installs activecal's build and test dependencies from Debian 12 packages.
# Idempotent: when every package is already present it returns at once
# without touching apt.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libceres-dev libeigen3-dev libopencv-dev
  libgoogle-glog-dev libgflags-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev gnuplot-nox
  chromium  # the report page is checked in headless chromium (tests/apps/report_page_test.cc)
  liburdfdom-dev liborocos-kdl-dev
  pybind11-dev python3-dev python3-numpy python3-pytest  # the Python module (python/) and its tests
  librosbag-dev libtf2-dev libtf2-msgs-dev libsensor-msgs-dev  # ROS 1 bags (estimation/recording)
  python3-rosbag python3-sensor-msgs python3-tf2-msgs  # the fuzzer's seed bags (tests/fuzz/make_bag_seeds.py)
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
