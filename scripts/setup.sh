#!/usr/bin/env bash
# Installs exactly the Debian 12 packages conifer needs that are missing; quiet and fast
# when all are there. Needs root (or sudo) only when something must be installed.
set -euo pipefail

packages=(
    build-essential cmake ninja-build pkg-config
    libglfw3-dev libglm-dev libopenimageio-dev
    libegl-dev libegl-mesa0 libgl1-mesa-dri libosmesa6-dev
    python3-glad libimgui-dev libcli11-dev nlohmann-json3-dev
    libgtest-dev libgmock-dev libbenchmark-dev
    xvfb xauth
)
# clang with libFuzzer for `make fuzz` only.
if [[ "${CONIFER_SETUP_FUZZ:-0}" == 1 ]]; then packages+=(clang libclang-rt-14-dev); fi

missing=()
for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done
if [[ ${#missing[@]} -eq 0 ]]; then
    exit 0
fi
echo "setup: installing ${missing[*]}"
sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"
