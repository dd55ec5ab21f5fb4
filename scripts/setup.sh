#!/usr/bin/env bash
# Installs every dependency of pa10cal from Debian 12 packages. Idempotent; run as root.
set -euo pipefail
PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev libboost-dev libboost-system-dev
  catch2 libcli11-dev nlohmann-json3-dev libyaml-cpp-dev
  liborocos-kdl-dev libkdl-parser-dev liburdfdom-dev libconsole-bridge-dev liburdfdom-tools libtinyxml2-dev
  can-utils user-mode-linux kmod iproute2
  qemu-system-x86 busybox-static cpio
  gnuplot-nox python3 python3-canmatrix
  clang libclang-rt-14-dev
  chromium fonts-liberation
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
else
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# Debian's own kernel for the QEMU guest of the vcan tests (hosts where user-mode Linux cannot
# boot): vmlinuz and the virtio, 9p and CAN modules, in /var/cache/pa10cal/guest-kernel.
$SUDO bash "$(dirname "$0")/../vcan/scripts/guest-kernel.sh" > /dev/null ||
  echo "setup: warning: no guest kernel for QEMU; the vcan tests need kernel CAN or user-mode Linux on this host"
echo "setup: done"
