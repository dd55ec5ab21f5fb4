#!/usr/bin/env bash
# pa10cal export-urdf on the CLI: a file check_urdf accepts, the warning for what a URDF cannot
# hold, errors that name the file. Usage: export_urdf.sh PA10CAL CALIBRATION_JSON
set -euo pipefail
pa10cal=$1 cal=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
grep -q -- "--calibration" <<<"$("$pa10cal" export-urdf --help)" || fail "no --help"
"$pa10cal" export-urdf --calibration "$cal" --out "$tmp/r.urdf" 2> "$tmp/err.log"
check_urdf "$tmp/r.urdf" > "$tmp/check.log" || fail "check_urdf: $(cat "$tmp/check.log")"
grep -q "root Link: tracker" "$tmp/check.log" || fail "root link is not the tracker frame"
[ "$(grep -c 'type="revolute"' "$tmp/r.urdf")" -eq 7 ] || fail "not 7 revolute joints"
grep -q "network is not in it" "$tmp/err.log" || fail "no warning about the network: $(cat "$tmp/err.log")"
# Errors name the file.
echo '{"schema": "pa10cal.calibration", "version": 1}' > "$tmp/bad.json"
if "$pa10cal" export-urdf --calibration "$tmp/bad.json" --out "$tmp/x.urdf" 2> "$tmp/e2.log"; then fail "a broken calibration was accepted"; fi
grep -q "bad.json" "$tmp/e2.log" || fail "unclear error: $(cat "$tmp/e2.log")"
[ ! -e "$tmp/x.urdf" ] || fail "a URDF was written for a broken calibration"
if "$pa10cal" export-urdf --calibration "$tmp/none.json" --out "$tmp/y.urdf" 2> "$tmp/e3.log"; then fail "a missing file was accepted"; fi
grep -q "none.json" "$tmp/e3.log" || fail "unclear error: $(cat "$tmp/e3.log")"
echo "export-urdf: check_urdf accepts the file (7 revolute joints, root tracker), warning and errors named"
