#!/usr/bin/env bash
# Installs every Debian package CathNav needs. Idempotent: when all is there it prints one line.
set -euo pipefail
PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev libboost-dev libboost-math-dev libboost-system-dev
  libtomlplusplus-dev libsqlite3-dev sqlite3
  libopenigtlink-dev libassimp-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  qtbase5-dev libqt5charts5-dev
  libspnav-dev libx11-dev libftdi1-dev
  clang libclang-rt-14-dev lld
  xvfb xauth
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi
echo "setup: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"
