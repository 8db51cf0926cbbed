#!/bin/bash
# CPU time a frame of `conifer view`, robust to the machine's load (docs/lod.md, "Where the
# frame goes"): the process's user + sys time of an F2-frame run minus an F1-frame run, over
# F2 - F1 (start-up, table loads and shader compilation cancel), and the longer run's p50.
# Usage: scripts/view_cpu_per_frame.sh BIN SCENE WxH [view options...]
#        F1, F2 from the environment (default 5, 65). Needs Xvfb unless DISPLAY is set.
set -euo pipefail
if [ $# -lt 3 ]; then
    echo "usage: $0 BIN SCENE WxH [view options...]" >&2
    exit 2
fi
if [ -z "${DISPLAY:-}" ]; then exec xvfb-run -a -s "-screen 0 1920x1080x24" "$0" "$@"; fi
BIN=$1 SCENE=$2 SIZE=$3
shift 3
F1=${F1:-5} F2=${F2:-65}
run() { # frames [view options...] -> "cpu_seconds p50_ms"
    local frames=$1 out
    shift
    # bash's own `time` (user, system seconds of the child): no program beyond setup's packages.
    local TIMEFORMAT='CPU %U %S'
    out=$( { time "$BIN" view "$SCENE" --size "$SIZE" --frames "$frames" --vsync off "$@"; } 2>&1 ) || {
        echo "$out" >&2
        exit 1
    }
    local cpu p50
    cpu=$(echo "$out" | awk '/^CPU/{print $2 + $3}')
    p50=$(echo "$out" | sed -n 's/.*frame p50 \([0-9.]*\) ms.*/\1/p')
    echo "$cpu ${p50:-nan}"
}
read -r c1 _ < <(run "$F1" "$@")
read -r c2 p50 < <(run "$F2" "$@")
awk -v a="$c1" -v b="$c2" -v n=$((F2 - F1)) -v p="$p50" \
    'BEGIN { printf "cpu per frame %.1f ms (frames %d..%d), frame p50 %s ms\n", (b - a) * 1000 / n, '"$F1"', '"$F2"', p }'
