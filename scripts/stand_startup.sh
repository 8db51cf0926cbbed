#!/bin/bash
# The stand's start-up, cold and warm (docs/species.md, Level 4's tables on disk): prints the
# `startup` block of `conifer render ... --stats` for two runs with an empty cache folder, then
# ROUNDS interleaved rounds of BASELINE (another binary, e.g. main's; optional), this binary
# with level 4's cached tables deleted, and this binary warm. Take the medians yourself.
#   scripts/stand_startup.sh [CONIFER] [BASELINE] [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-./build/conifer}
BASE=${2:-}
ROUNDS=${3:-3}
SCENE=assets/scenes/forest_stand.json
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
C=$WORK/cache
one() { # label binary
    CONIFER_CACHE_DIR=$C "$2" render $SCENE -o "$WORK/$1.png" --size 64x36 --level 4 --stats 2>/dev/null > "$WORK/$1.json"
    python3 - "$1" "$WORK/$1.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[2]))["startup"]
g = lambda k: s.get(k, "-")
print("%-8s world %6.0f ms  renderer %6.0f ms  lod_pass %6.0f ms  total %6.0f ms  level-4 tables %s ms "
      "(computed %s, from disk %s, shared %s)" % (sys.argv[1], s["world_ms"], s["renderer_ms"], s["lod_pass_ms"],
      s["total_ms"], round(s["tree_tables_ms"]) if "tree_tables_ms" in s else "-", g("tree_tables_computed"),
      g("tree_tables_from_disk"), g("tree_tables_shared")))
PY
}
for i in 1 2; do rm -rf "$C"; mkdir -p "$C"; one cold$i "$BIN"; done
for i in $(seq 1 "$ROUNDS"); do
    if [ -n "$BASE" ]; then one base$i "$BASE"; fi
    rm -f "$C"/tree-volume-*.bin; one l4cold$i "$BIN"
    one warm$i "$BIN"
done
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
