#!/usr/bin/env bash
# Installs exactly the Debian 12 packages conifer needs that are missing (the list is
# scripts/packages.txt); quiet and fast when all are there. Needs root (or sudo) only when
# something must be installed. CONIFER_SETUP_FUZZ=1 adds the `fuzz:` packages.
set -euo pipefail

packages=()
while read -r line; do
    line=${line%%#*}
    [[ -z "${line// }" ]] && continue
    if [[ $line == fuzz:* ]]; then
        [[ "${CONIFER_SETUP_FUZZ:-0}" == 1 ]] || continue
        line=${line#fuzz:}
    fi
    packages+=($line)
done < "$(dirname "$0")/packages.txt"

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
