#!/usr/bin/env bash
# The report page renders in headless Chromium: every image loads (the page counts its own broken
# images on load; the test reads the rendered DOM), the headline table is there, no CLI dump.
set -euo pipefail
pa10cal=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
browser=$(command -v chromium || command -v chromium-browser || true)
[ -n "$browser" ] || fail "chromium not installed (scripts/setup.sh installs it)"
"$pa10cal" experiment --out-dir "$tmp/report" > "$tmp/exp.log" 2>&1 || fail "experiment: $(tail -3 "$tmp/exp.log")"
page="$tmp/report/index.html"
[ -s "$page" ] || fail "no index.html"
# Self-contained: every src/href is relative and exists.
grep -o "src='[^']*'" "$page" | sed "s/src='//;s/'$//" | while read -r f; do
  case "$f" in /*|http*) fail "absolute link $f";; esac
  [ -s "$tmp/report/$f" ] || fail "missing $f"
done
# No machine path on the page: the shipped twin is named as shipped, not by this machine's path to it.
share=$(cd "$(dirname "$pa10cal")/../share/pa10cal" 2>/dev/null && pwd || true)
if [ -n "$share" ] && grep -q "$share" "$page"; then fail "the page shows a machine path: $(grep -o "$share[^ <]*" "$page" | head -1)"; fi
grep -q 'twins/default.yaml (shipped)' "$page" || fail "the page does not name the twin"
dom="$tmp/dom.html"
timeout 120 "$browser" --headless --no-sandbox --disable-gpu --user-data-dir="$tmp/profile" \
  --virtual-time-budget=5000 --dump-dom "file://$page" > "$dom" 2> "$tmp/chromium.log" \
  || fail "chromium: $(tail -3 "$tmp/chromium.log")"
grep -q 'data-broken-images="0"' "$dom" || fail "broken images: $(grep -o 'data-[a-z-]*="[0-9]*"' "$dom" | tr '\n' ' ')"
images=$(grep -o 'data-images="[0-9]*"' "$dom" | grep -o '[0-9]*')
[ "${images:-0}" -ge 1 ] || fail "no images counted (the page's load check did not run)"
grep -q 'id="headline-table"' "$dom" || fail "no headline table"
grep -q '<td><b>shipped: ' "$dom" || fail "headline without the shipped method"
grep -q 'id="trials"' "$dom" || fail "no methods x trials table"
grep -q 'id="parameters"' "$dom" || fail "no parameter table"
grep -q 'id="cv"' "$dom" || fail "no cross-validation table"
if grep -q '<pre>' "$dom"; then fail "CLI dump (<pre>) in the page"; fi
if grep -qi 'acceptance' "$dom"; then fail "internal wording in the page"; fi
echo "PASS: report renders in Chromium, $images images loaded, headline, trials, parameters and CV tables present"
