#!/usr/bin/env bash
# `conifer view` in a real window under Xvfb (Mesa GLX, llvmpipe), against the headless
# `conifer render` (EGL, llvmpipe) of the same camera:
#  1. --play a path, F12-path screenshot at the end  == render of the last keyframe
#  2. the same, the window's own pixels (present.frag) == render, within one 8-bit code
#  3. --script: 10 frames of W at 20 m/s, dt 0.1 s -> the eye moved 20 m along the view
#  4. recording with P through a script writes a path that --play accepts
#  5. R on a scene file that no longer loads keeps the old scene and reports the error
#  6. the panel's forest rebuild: a new forest, and a failing one that keeps the old
#  7. bad input (path, script) exits 2 before a window opens
# Without xvfb-run it fails, naming the package: setup installs it (scripts/packages.txt).
set -u
conifer=$1
src=$2
for program in xvfb-run:xvfb xauth:xauth python3:python3; do
    command -v "${program%%:*}" >/dev/null || {
        echo "FAIL: ${program%%:*} is not installed: install the Debian package ${program#*:} (make setup does)"; exit 1; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
xrun() { timeout 300 xvfb-run -a -s "-screen 0 1280x1024x24" "$conifer" view "$@" --vsync off; }
# A terrain-only scene of this folder (fast under llvmpipe, no grammar paths: it can be copied).
scene=$src/tests/viewer/terrain_only.json

# Keyframe values exactly representable in float and in the metadata's 6 digits.
cat > "$tmp/path.json" <<'JSON'
{"format": "conifer-camera-path", "version": 1, "scene": "small_forest.json", "keyframes": [
  {"t": 0, "eye": [0, 60, 260], "target": [0, 20, 0], "fov": 45},
  {"t": 1, "eye": [40, 50, 200], "target": [0, 20, 0], "fov": 50}]}
JSON
# The comparison scene has trees (3 explicit + 4 random pines, explicit needles at level 0).
forest=$src/assets/scenes/small_forest.json
# 12 frames: frame k (from 0) shows t = 0.1 k, so the last one (t = 1.1) is past the path's
# end (t = 1) and shows its last keyframe; each is a level-0 frame (~1 s on llvmpipe here).
xrun "$forest" --level 0 --play "$tmp/path.json" --fixed-dt 0.1 --frames 12 --size 320x180 --no-panel \
    --screenshot-at-end "$tmp/shot.png" --window-shot-at-end "$tmp/window.png" > "$tmp/log" 2>&1 \
    || { echo "FAIL: view --play exited $?"; cat "$tmp/log"; fail=1; }
"$conifer" render "$forest" --level 0 --size 320x180 --eye 40,50,200 --target 0,20,0 --fov 50 -o "$tmp/render.png" \
    > /dev/null || { echo "FAIL: render"; fail=1; }
# 1. Same renderer code, both llvmpipe: the frames agree to the float (measured: max_abs 0).
#    1e-6 linear leaves room for nothing but rounding.
"$conifer" diff "$tmp/shot.png" "$tmp/render.png" --fail 1e-6 > "$tmp/d1" \
    || { echo "FAIL: screenshot differs from render"; cat "$tmp/d1"; fail=1; }
# 2. The window's pixels went through present.frag's sRGB encode and the GPU's float->8-bit
#    conversion, the PNG through the writer's: they may differ by one 8-bit code, which near
#    white is 2.28/255 = 0.0089 linear (measured: 0.0083 on 0.01 % of the pixels).
#    The window shows 1 sample a pixel; the scene asks for 4 (render and screenshots).
"$conifer" render "$forest" --level 0 --spp 1 --size 320x180 --eye 40,50,200 --target 0,20,0 --fov 50 \
    -o "$tmp/render1.png" > /dev/null || { echo "FAIL: render --spp 1"; fail=1; }
"$conifer" diff "$tmp/window.png" "$tmp/render1.png" --fail 0.009 --fail-percent 0.5 > "$tmp/d2" \
    || { echo "FAIL: window pixels differ from render"; cat "$tmp/d2"; fail=1; }
grep -h -E "max_abs|fail_fraction" "$tmp/d1" "$tmp/d2" | tr -d " ," | paste -sd " "
"$conifer" info "$tmp/window.png" | grep -q '"conifer:capture": "window"' \
    || { echo "FAIL: window image lacks conifer:capture metadata"; fail=1; }

# 3. Scripted flight: W for 10 frames of 0.1 s at the default 20 m/s from the scene camera:
#    20 m along the unit view direction (the scene's camera is read from the scene file).
cat > "$tmp/fly.json" <<'JSON'
{"format": "conifer-view-script", "version": 1, "steps": [{"frames": 10, "hold": ["W"]}]}
JSON
xrun "$scene" --script "$tmp/fly.json" --fixed-dt 0.1 --size 160x90 --screenshot-at-end "$tmp/fly.png" \
    > "$tmp/log" 2>&1 || { echo "FAIL: view --script exited $?"; cat "$tmp/log"; fail=1; }
cam=$("$conifer" info "$tmp/fly.png" | grep '"conifer:camera"' | sed 's/.*eye=\([^ ]*\) .*/\1/')
python3 - "$cam" "$scene" <<'PY' || fail=1
import json, math, sys
got = [float(v) for v in sys.argv[1].split(",")]
c = json.load(open(sys.argv[2]))["camera"]
d = [t - e for t, e in zip(c["target"], c["eye"])]; n = math.sqrt(sum(x * x for x in d))
want = [e + 20 * x / n for e, x in zip(c["eye"], d)]
err = max(abs(a - b) for a, b in zip(got, want))
print(f"scripted flight: eye {got}, expected {[round(w, 4) for w in want]}, error {err:.2e} m")
sys.exit(0 if err < 1e-3 else 1)
PY

# 4. Record with P through a script, then replay the recording.
cat > "$tmp/rec.json" <<'JSON'
{"format": "conifer-view-script", "version": 1, "steps": [
  {"frames": 5, "hold": ["W"], "press": ["P"]}, {"frames": 5, "look": [10, 0], "hold": ["D"]},
  {"frames": 1, "press": ["P"]}]}
JSON
xrun "$scene" --script "$tmp/rec.json" --fixed-dt 0.1 --size 160x90 --record-to "$tmp/recorded.json" \
    > "$tmp/log" 2>&1 || { echo "FAIL: recording exited $?"; cat "$tmp/log"; fail=1; }
n=$(grep -c '"t":' "$tmp/recorded.json" 2>/dev/null)
[[ "$n" -ge 10 ]] || { echo "FAIL: recorded path has ${n:-no} keyframes, expected >= 10"; fail=1; }
xrun "$scene" --play "$tmp/recorded.json" --fixed-dt 0.1 --frames 12 --size 160x90 > "$tmp/log" 2>&1 \
    || { echo "FAIL: replaying the recording exited $?"; cat "$tmp/log"; fail=1; }

# 5. R with a scene file that no longer loads: the old scene stays (the screenshot equals
#    the render of the good scene), the error is reported, exit 0. The file is broken once
#    the window is up; the script then idles for 1000 frames before pressing R (~3 s here at
#    ~3 ms a frame; the shell needs one 50 ms poll and one write).
cp "$scene" "$tmp/live.json"
cat > "$tmp/reload.json" <<'JSON'
{"format": "conifer-view-script", "version": 1, "steps": [{"frames": 1000}, {"frames": 2, "press": ["R"]}]}
JSON
xrun "$tmp/live.json" --script "$tmp/reload.json" --size 160x90 --screenshot-at-end "$tmp/reload.png" \
    > "$tmp/reload.log" 2>&1 &
viewer=$!
for _ in $(seq 1 600); do grep -q "Esc quits" "$tmp/reload.log" 2>/dev/null && break; sleep 0.05; done
echo '{"camera": {"fov": "wide"}}' > "$tmp/live.json"
wait $viewer; code=$?
grep -q "reload failed, the previous scene stays: .*live.json: camera.fov: expected a number" "$tmp/reload.log" \
    && [[ $code -eq 0 ]] || { echo "FAIL: reload of a broken scene: exit $code"; cat "$tmp/reload.log"; fail=1; }
"$conifer" render "$scene" --size 160x90 -o "$tmp/good.png" > /dev/null
"$conifer" diff "$tmp/reload.png" "$tmp/good.png" --fail 1e-6 > /dev/null \
    || { echo "FAIL: after a failed reload the old scene is not the one shown"; fail=1; }

# 6. The panel's "rebuild forest" (through the script): 12 random trees (+ the scene's 3
#    explicit ones = 15); then a count over the forest limit fails naming forest.count;
#    then a rebuild with the panel's values as they are gives 15 again: the failed one left
#    the 12-tree scene in place.
cat > "$tmp/rebuild.json" <<'JSON'
{"format": "conifer-view-script", "version": 1, "steps": [
  {"frames": 2, "rebuild": {"trees": 12, "seed": 5}}, {"frames": 2, "rebuild": {"trees": 2000000000}},
  {"frames": 2, "rebuild": {}}]}
JSON
xrun "$src/assets/scenes/small_forest.json" --script "$tmp/rebuild.json" --size 160x90 > "$tmp/rebuild.log" 2>&1 \
    || { echo "FAIL: rebuild script exited $?"; cat "$tmp/rebuild.log"; fail=1; }
[[ $(grep -c "forest rebuilt in .* ms (15 trees)" "$tmp/rebuild.log") -eq 2 ]] \
    && grep -q "forest rebuilt failed: .*forest.count" "$tmp/rebuild.log" \
    || { echo "FAIL: forest rebuild"; cat "$tmp/rebuild.log"; fail=1; }

# 7. Bad input: exit 2 with the file and key, no window needed.
echo '{"format": "conifer-camera-path", "version": 1, "keyframes": [{"t": 0, "eye": [0,0,0]}]}' > "$tmp/bad.json"
out=$(xrun "$scene" --play "$tmp/bad.json" 2>&1); code=$?
[[ $code -eq 2 && "$out" == *"bad.json: keyframes[0].target"* ]] || { echo "FAIL: bad path: exit $code: $out"; fail=1; }
out=$(xrun "$scene" --script "$tmp/bad.json" 2>&1); code=$?
[[ $code -eq 2 && "$out" == *"bad.json: format"* ]] || { echo "FAIL: bad script: exit $code: $out"; fail=1; }

[[ $fail -eq 0 ]] && echo "viewer under Xvfb: all checks passed"
exit $fail
