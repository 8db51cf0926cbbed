#!/usr/bin/env bash
# Runs every case of tests/bad-input/cases.txt through the real binary: the exit code must
# match, the message must contain the expected text, nothing may crash (exit >= 128) or
# hang (10 s per case), and no output file may appear.
set -u
conifer=$1
dir=$2
failures=0
cases=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
while IFS= read -r line; do
    [[ -z "$line" || "$line" == \#* ]] && continue
    expect_code=$(echo "$line" | cut -d'|' -f1 | xargs)
    args=$(echo "$line" | cut -d'|' -f2 | sed 's/^ *//; s/ *$//')
    text=$(echo "$line" | cut -d'|' -f3- | sed 's/^ *//; s/ *$//')
    case_tmp="$tmp/$cases"
    mkdir -p "$case_tmp"
    args=${args//@/$dir/}
    args=${args//%/$case_tmp}
    cases=$((cases + 1))
    # shellcheck disable=SC2086
    output=$(timeout 10 "$conifer" $args 2>&1)
    code=$?
    if [[ $code -ne $expect_code ]]; then
        echo "FAIL: conifer $args: exit $code, expected $expect_code"; echo "$output" | head -5
        failures=$((failures + 1)); continue
    fi
    if [[ -n "$text" && "$output" != *"$text"* ]]; then
        echo "FAIL: conifer $args: message lacks '$text':"; echo "$output" | head -5
        failures=$((failures + 1)); continue
    fi
    if [[ $(echo "$output" | wc -l) -gt 3 && $expect_code -ne 2 ]]; then
        echo "FAIL: conifer $args: more than one message"; failures=$((failures + 1)); continue
    fi
    if ls "$case_tmp" | grep -q .; then
        echo "FAIL: conifer $args: left a file behind: $(ls "$case_tmp")"; failures=$((failures + 1))
    fi
done < "$dir/cases.txt"
# Every file of the corpus is exercised.
for f in "$dir"/scenes/* "$dir"/grammars/*; do
    [[ -e "$f" ]] || continue
    rel=${f#"$dir"/}
    if ! grep -q -- "@$rel" "$dir/cases.txt"; then
        if [[ "$rel" == grammars/* ]]; then
            # Grammars are checked in detail by test_lsystem; here they must exit 2 cleanly.
            out=$(timeout 10 "$conifer" lsystem "$f" 2>&1); code=$?
            cases=$((cases + 1))
            if [[ $code -ne 2 || "$out" != *"$(basename "$f")"* ]]; then
                echo "FAIL: conifer lsystem $rel: exit $code: $out" | head -3; failures=$((failures + 1))
            fi
        else
            echo "FAIL: $rel is not listed in cases.txt"; failures=$((failures + 1))
        fi
    fi
done
echo "bad input: $((cases - failures)) passed, $failures failed"
[[ $failures -eq 0 ]]
