#!/usr/bin/env bash
# scripts/check_programs.py on small trees of its own: a test that calls a program from a
# package that packages.txt does not list fails, naming the file, the line, the program and
# the package; listing the package (or calling only essential programs) passes.
set -u
src=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
mkdir -p "$tmp/repo/scripts" "$tmp/repo/tests/x" "$tmp/repo/.ci"
cp "$src/scripts/check_programs.py" "$tmp/repo/scripts/"
printf 'make test\n' > "$tmp/repo/.ci/run"
printf 'all:\n\t$(MAKE) -C sub\n' > "$tmp/repo/Makefile"
printf 'add_test(NAME t COMMAND bash run.sh)\n' > "$tmp/repo/CMakeLists.txt"
cat > "$tmp/repo/tests/x/run.sh" <<'SH'
#!/usr/bin/env bash
# cmake in a comment is not a call
out=$(cmake --version | head -1)
echo "cmake is data here"
SH
printf 'build-essential\n' > "$tmp/repo/scripts/packages.txt"
python3 "$src/scripts/check_programs.py" "$tmp/repo" > "$tmp/out" 2>&1
code=$?
[[ $code -eq 1 ]] || { echo "FAIL: an unlisted package passed (exit $code)"; cat "$tmp/out"; fail=1; }
grep -q 'tests/x/run.sh:3: calls `cmake` from the Debian package `cmake`' "$tmp/out" \
    || { echo "FAIL: the error does not name file, line, program and package:"; cat "$tmp/out"; fail=1; }
[[ $(grep -c 'calls `cmake`' "$tmp/out") -eq 1 ]] || { echo "FAIL: comment or string counted as a call"; cat "$tmp/out"; fail=1; }
printf 'build-essential\ncmake\n' > "$tmp/repo/scripts/packages.txt"
python3 "$src/scripts/check_programs.py" "$tmp/repo" > "$tmp/out" 2>&1 \
    || { echo "FAIL: a listed package failed"; cat "$tmp/out"; fail=1; }
# A program nobody installed is an error too.
printf 'no-such-program-conifer --help\n' >> "$tmp/repo/tests/x/run.sh"
python3 "$src/scripts/check_programs.py" "$tmp/repo" > "$tmp/out" 2>&1 \
    && { echo "FAIL: a missing program passed"; fail=1; }
grep -q 'no-such-program-conifer`, which is not installed' "$tmp/out" || { echo "FAIL: missing program not named"; cat "$tmp/out"; fail=1; }
# The project itself: every program its tests, Makefile and scripts call comes from setup.
python3 "$src/scripts/check_programs.py" "$src" || fail=1
[[ $fail -eq 0 ]] && echo "check_programs: all checks passed"
exit $fail
