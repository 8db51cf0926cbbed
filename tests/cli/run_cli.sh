#!/usr/bin/env bash
# Exit codes and help of the real binary; output images are complete and carry metadata.
set -u
conifer=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() { # description, expected exit, command...
    local what=$1 expect=$2; shift 2
    "$@" >"$tmp/out" 2>&1; local code=$?
    if [[ $code -ne $expect ]]; then echo "FAIL: $what: exit $code, expected $expect"; head -5 "$tmp/out"; fail=1; fi
}
check "--help" 0 "$conifer" --help
for sub in info render diff view lsystem; do check "$sub --help" 0 "$conifer" $sub --help; done
check "no subcommand is usage" 2 "$conifer"
check "render default scene" 0 "$conifer" render -o "$tmp/a.png" --size 64x36
# The default forest's start-up takes seconds; the other renders use the old, small default.
small=$src/assets/scenes/small_forest_default.json
check "render exr" 0 "$conifer" render "$small" -o "$tmp/a.exr" --size 64x36
check "identical images" 0 "$conifer" diff "$tmp/a.png" "$tmp/a.png"
check "render other camera" 0 "$conifer" render "$small" -o "$tmp/b.png" --size 64x36 --eye 100,80,100
check "different images fail" 1 "$conifer" diff "$tmp/a.png" "$tmp/b.png" -o "$tmp/heat.png"
[[ -s "$tmp/heat.png" ]] || { echo "FAIL: no heat map"; fail=1; }
"$conifer" render "$small" -o "$tmp/c.png" --size 32x18 >/dev/null 2>&1
check "size mismatch" 2 "$conifer" diff "$tmp/a.png" "$tmp/c.png"
# Metadata: the scene hash, camera, backend and renderer (read by `conifer info IMAGE`).
meta=$("$conifer" info "$tmp/a.png" 2>&1) || { echo "FAIL: info a.png: $meta"; fail=1; }
for key in conifer:scene_hash conifer:camera conifer:backend conifer:renderer; do
    [[ "$meta" == *"\"$key\""* ]] || { echo "FAIL: PNG metadata lacks $key"; fail=1; }
done
[[ "$meta" == *'"width": 64'* && "$meta" == *'"height": 36'* ]] || { echo "FAIL: info size: $meta"; fail=1; }
check "info of a missing image is bad input" 2 "$conifer" info "$tmp/missing.png"
# Without a display, view says so, exits 3 and points to render.
out=$(env -u DISPLAY -u WAYLAND_DISPLAY "$conifer" view 2>&1); code=$?
[[ $code -eq 3 && "$out" == *"render"* ]] || { echo "FAIL: view without display: exit $code: $out"; fail=1; }
# info is JSON with the egl backend available here.
"$conifer" info > "$tmp/info.json" || { echo "FAIL: info"; fail=1; }
grep -q '"egl"' "$tmp/info.json" || { echo "FAIL: info lacks egl"; fail=1; }
# An existing good image survives a failing render to the same path.
cp "$tmp/a.png" "$tmp/keep.png"
"$conifer" render "$src/tests/bad-input/scenes/wrong_type_fov.json" -o "$tmp/keep.png" >/dev/null 2>&1
cmp -s "$tmp/a.png" "$tmp/keep.png" || { echo "FAIL: failed render touched the existing image"; fail=1; }
# A camera path renders headless to a folder of frames.
check "render --path" 0 "$conifer" render "$src/tests/viewer/terrain_only.json" --path "$src/assets/paths/paper_5_2_204_trees_flythrough.json" --frames "$tmp/frames" --size 32x18 --fps 1
n=$(ls "$tmp/frames" 2>/dev/null | grep -c '^frame_.*png$')
[[ $n -ge 2 ]] || { echo "FAIL: render --path wrote $n frames"; fail=1; }
[[ $fail -eq 0 ]] && echo "cli: all checks passed"
exit $fail
