#!/usr/bin/env bash
# pa10cal --version, the grouped help (measure, calibrate, compensate, analyse, hardware: every
# subcommand under one), --quiet before or after the subcommand, joint columns named for any arm,
# an enum option's bad name refused naming the flag and the names of its table.
# Usage: help_version.sh PA10CAL PA10RT SOURCE_DIR
set -euo pipefail
pa10cal=$1 pa10rt=$2 src=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

version=$(grep -oP 'project\(pa10cal VERSION \K[0-9.]+' "$src/CMakeLists.txt")
[ "$("$pa10cal" --version)" = "pa10cal $version" ] || fail "pa10cal --version: $("$pa10cal" --version)"
[ "$("$pa10rt" --version)" = "pa10rt $version" ] || fail "pa10rt --version"

"$pa10cal" --help > "$tmp/help"
groups=$(grep -E '^[A-Z][a-z]+:$' "$tmp/help" | grep -v Options | tr -d ':' | tr '\n' ' ')
[ "$groups" = "Measure Calibrate Compensate Analyse Hardware " ] || fail "help groups: $groups"
# Every subcommand listed exactly once, inside a group.
n=$(awk '/^(Measure|Calibrate|Compensate|Analyse|Hardware):$/{g=1; next} g && /^  [a-z]/{print $1}' "$tmp/help" | sort | uniq -d | wc -l)
[ "$n" = 0 ] || fail "a subcommand listed twice"
for c in fk ik calibrate correct campaign demo run drive soak iso9283 export-urdf; do
  awk '/^(Measure|Calibrate|Compensate|Analyse|Hardware):$/{g=1; next} g && /^  [a-z]/{print $1}' "$tmp/help" | grep -qx "$c" ||
    fail "$c is not under a group"
done
# No help names the PA10's seven joint columns as the only ones.
for c in "" fk ik simulate oi select-points select-experiment run; do
  if "$pa10cal" $c --help | grep -q 'q1_rad\.\.q7_rad'; then fail "pa10cal $c --help says q1_rad..q7_rad"; fi
done

# --quiet (before or after the subcommand): the information messages go, the output stays.
"$pa10cal" points --set grid --out "$tmp/g.csv"
"$pa10cal" ik --targets "$tmp/g.csv" --out "$tmp/q.csv" > /dev/null
"$pa10cal" simulate --joints "$tmp/q.csv" --out "$tmp/m.csv"
"$pa10cal" calibrate --method geometric --measurements "$tmp/m.csv" --out "$tmp/c1.json" > "$tmp/loud.out" 2> "$tmp/loud.err"
"$pa10cal" --quiet calibrate --method geometric --measurements "$tmp/m.csv" --out "$tmp/c2.json" > "$tmp/q1.out" 2> "$tmp/q1.err"
"$pa10cal" calibrate --method geometric --measurements "$tmp/m.csv" --out "$tmp/c3.json" -q > "$tmp/q2.out" 2> "$tmp/q2.err"
grep -q "info" "$tmp/loud.err" || grep -q "calibrate:" "$tmp/loud.err" || fail "the loud run printed no information on stderr"
[ "$(wc -l < "$tmp/q1.err")" -lt "$(wc -l < "$tmp/loud.err")" ] || fail "--quiet (before) printed as much as without it"
cmp -s "$tmp/q1.err" "$tmp/q2.err" || fail "--quiet after the subcommand differs from before it"
diff <(sed "s/c1.json//" "$tmp/loud.out") <(sed "s/c2.json//" "$tmp/q1.out") > /dev/null || fail "--quiet changed the output"
# An unknown command is an error naming it, with or without --help.
for args in "nosuchcommand --help" "nosuchcommand"; do
  if "$pa10cal" $args > "$tmp/u.out" 2> "$tmp/u.err"; then fail "pa10cal $args exited 0"; fi
  grep -q "unknown command 'nosuchcommand'" "$tmp/u.err" || fail "pa10cal $args: $(cat "$tmp/u.err")"
done
# An enum option refuses a name outside its table naming the flag and every allowed name, and
# writes nothing.
for args in "demo --arm bogus --out-dir $tmp/never" "calibrate --loss bogus --measurements $tmp/m.csv --out $tmp/never.json"; do
  if "$pa10cal" $args > "$tmp/e.out" 2> "$tmp/e.err"; then fail "pa10cal $args exited 0"; fi
  grep -q -- "--arm: unknown name 'bogus' (auto|pa10-can|simulated)\|--loss: unknown name 'bogus' (squared|huber|cauchy)" "$tmp/e.err" ||
    fail "pa10cal $args: $(cat "$tmp/e.err")"
done
[ ! -e "$tmp/never" ] && [ ! -e "$tmp/never.json" ] || fail "a refused enum option wrote output"
echo "help_version: ok"
