#!/usr/bin/env bash
# The same scene, seed and backend rendered by two separate processes must give the same
# pixels: `conifer diff` of the two EXRs (linear float) must report max_abs == 0.
# Usage: run_twice.sh CONIFER SCENE BACKEND. Exit 77 (ctest: skipped) without a GL context.
set -u
conifer=$1 scene=$2 backend=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for run in a b; do
    "$conifer" render "$scene" -o "$tmp/$run.exr" --size 256x192 --backend "$backend" \
        > "$tmp/$run.log" 2>&1
    code=$?
    if [[ $code -eq 3 ]]; then echo "skipped: no $backend context: $(head -1 "$tmp/$run.log")"; exit 77; fi
    if [[ $code -ne 0 ]]; then echo "FAIL: render $run exited $code:"; cat "$tmp/$run.log"; exit 1; fi
done
"$conifer" diff "$tmp/a.exr" "$tmp/b.exr" > "$tmp/diff.json" 2>&1
code=$?
max_abs=$(sed -n 's/.*"max_abs": *\([^,}]*\).*/\1/p' "$tmp/diff.json" | head -1)
echo "two processes, backend $backend: max_abs = $max_abs (diff exit $code)"
if [[ -z "$max_abs" ]]; then echo "FAIL: no max_abs in:"; cat "$tmp/diff.json"; exit 1; fi
# Exactly zero: any difference at all means a source of nondeterminism.
awk -v m="$max_abs" 'BEGIN { exit !(m + 0 == 0) }' || { echo "FAIL: the two renders differ"; exit 1; }
