#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs every Debian 12 package trackbench needs to build, run and test. Idempotent.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git clang clang-format
  libclang-rt-14-dev
  cyclonedds-dev cyclonedds-tools
  libsundials-dev
  libcmocka-dev
  libsqlite3-dev sqlite3
  libzstd-dev zlib1g-dev zstd
  libcyaml-dev libyaml-dev
  libsystemd-dev
  gnuplot-nox libjansson-dev
  can-utils user-mode-linux iproute2 nftables
  python3 openssl
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
