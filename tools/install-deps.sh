#!/usr/bin/env bash
# Installs everything binlight builds and tests with, from Debian 12's archive
# only. Run as root (or through sudo). Safe to run again.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config ccache git clang-format
  # hardware and robot-link drivers
  libaravis-dev libusb-1.0-0-dev libmodbus-dev libgpiod-dev libsystemd-dev
  # geometry, vision, the OpenCV structured-light reference
  libeigen3-dev libopencv-dev libopencv-contrib-dev
  # config, command line, JSON
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # real peers for the robot-link tests and bench sessions: a Modbus master,
  # linked pty pairs for serial and Modbus RTU
  mbpoll socat
  # the test peer of the Aravis camera driver: arv-fake-gv-camera-0.8, a
  # GigE Vision camera on the loopback interface (Debian ships it in
  # aravis-tools, not aravis-tools-cli)
  aravis-tools
)

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  sudo="sudo"
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
