#!/usr/bin/env bash
# Installs every dependency of pa10cal from Debian 12 packages. Idempotent; run as root.
set -euo pipefail
PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev libboost-dev libboost-system-dev
  catch2 libcli11-dev nlohmann-json3-dev libyaml-cpp-dev
  liborocos-kdl-dev libkdl-parser-dev liburdfdom-tools
  can-utils user-mode-linux kmod iproute2
  gnuplot-nox python3 python3-canmatrix
  clang libclang-rt-14-dev
  chromium fonts-liberation
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "setup: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
