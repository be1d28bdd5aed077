#!/usr/bin/env bash
# Installs every build, test and run dependency of Dorsa from Debian 12 packages.
# Idempotent: packages already present are left alone. Uses sudo when not run as root.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git
  # libraries
  libeigen3-dev libboost1.81-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libfmt-dev
  libmujoco-dev libqhull-dev libncurses-dev  # mujoco's CMake target names libqhull_r's include dir
  libssl-dev  # sessions: SHA-256 of the script in the manifest (libcrypto)
  libzstd-dev  # sessions: compressed telemetry blocks
  # clinical reports: plots (gnuplot's svg terminal), PDF and the tests' rendering (headless
  # Chromium), the font both use
  gnuplot-nox chromium fonts-dejavu-core
  poppler-utils  # the report tests read the PDF back (pdfinfo, pdftotext, pdftoppm)
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev librapidcheck-dev
  # libFuzzer and sanitizers (clang's runtime), symbolized reports
  clang libclang-rt-14-dev llvm-14
  # end-to-end test tools
  tmux socat python3
)

if [ "$(id -u)" -eq 0 ]; then sudo=(); else sudo=(sudo); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -q
# libboost1.81-dev conflicts with (and replaces) the default libboost-dev 1.74.
"${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
