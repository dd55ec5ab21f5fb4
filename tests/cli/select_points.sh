#!/usr/bin/env bash
# pa10cal select-points --candidates on the real Motoman poses: the chosen rows are rows of the
# input, verbatim and distinct; the same seed gives the same file; bad input names the file.
# Usage: select_points.sh PA10CAL SOURCE_DIR SHARED_DIR
set -euo pipefail
pa10cal=$1 src=$2 shared=$3
data=$shared/data/motoman-left-leica/measurements.csv
robot=$src/robots/motoman-left.yaml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

for method in ga exchange; do
  "$pa10cal" select-points --robot "$robot" --candidates "$data" --count 8 --method $method --seed 3 \
    --out "$tmp/$method.csv" --history "$tmp/$method-history.csv" 2>"$tmp/$method.log"
  head -1 "$tmp/$method.csv" | cmp -s - <(head -1 "$data") || fail "$method: header differs from the input's"
  rows=$(grep -vc '^#' "$tmp/$method.csv" || true)
  [ "$rows" -eq 9 ] || fail "$method: expected a header and 8 rows, got $rows lines"
  grep -v '^#' "$tmp/$method.csv" | tail -n +2 | while IFS= read -r line; do
    grep -qxF -- "$line" "$data" || fail "$method: row not in the input: $line"
  done
  [ "$(grep -v '^#' "$tmp/$method.csv" | tail -n +2 | sort -u | wc -l)" -eq 8 ] || fail "$method: rows not distinct"
  grep -q 'O1 0\.1' "$tmp/$method.log" || fail "$method: no O1 on stderr: $(cat "$tmp/$method.log")"
  [ "$(wc -l < "$tmp/$method-history.csv")" -gt 1 ] || fail "$method: empty history"
  # Same seed, same choice.
  "$pa10cal" select-points --robot "$robot" --candidates "$data" --count 8 --method $method --seed 3 \
    --out "$tmp/$method-again.csv" 2>/dev/null
  cmp -s "$tmp/$method.csv" "$tmp/$method-again.csv" || fail "$method: the same seed chose differently"
  # The chosen rows are a valid joints file for `pa10cal oi`.
  "$pa10cal" oi --robot "$robot" --joints "$tmp/$method.csv" > "$tmp/$method-oi.txt" || fail "$method: oi refused the rows"
done

# More points than candidates: refused, naming the file.
if "$pa10cal" select-points --robot "$robot" --candidates "$tmp/ga.csv" --count 9 2>"$tmp/err.log" >/dev/null; then
  fail "--count 9 of 8 candidates was accepted"
fi
grep -q "ga.csv has 8 postures" "$tmp/err.log" || fail "unclear error: $(cat "$tmp/err.log")"
# A broken joints file: the error names file, line and column.
{ head -3 "$data"; echo "999,6.2e-05,abc,0,0,0,0,0,0,0,0"; } > "$tmp/bad.csv"
if "$pa10cal" select-points --robot "$robot" --candidates "$tmp/bad.csv" --count 2 2>"$tmp/err2.log" >/dev/null; then
  fail "a non-numeric angle was accepted"
fi
grep -q "bad.csv" "$tmp/err2.log" && grep -q "q2_rad" "$tmp/err2.log" || fail "unclear error: $(cat "$tmp/err2.log")"
echo "select-points --candidates: ga and exchange chose 8 distinct rows of the input, deterministic; bad input named"
