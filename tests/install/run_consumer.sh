#!/usr/bin/env bash
# Installs the build into a fresh prefix (cmake --install), builds tests/install/consumer against
# it with find_package(pa10cal), runs it, and runs the installed pa10cal, which must find its
# robots and twins relative to the install (no source directory).
# Usage: run_consumer.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
cmake -S "$here/consumer" -B "$tmp/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/configure.log" || { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/build" > "$tmp/build.log" || { cat "$tmp/build.log"; exit 1; }
"$tmp/build/consumer" "$tmp/prefix/share/pa10cal/robots/pa10-7c.yaml"
# The installed program: its default robot is the installed one.
printf 'q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,q7_rad\n0,0.5,0,1.2,0,0.4,0\n' > "$tmp/q.csv"
(cd / && "$tmp/prefix/bin/pa10cal" fk --joints "$tmp/q.csv")
# The help names the default as shipped (no machine path), and the default read is the installed
# file: a marked copy of it is what fk reports using.
grep -q "robots/pa10-7c.yaml (shipped)" <("$tmp/prefix/bin/pa10cal" fk --help) ||
  { echo "FAIL: the installed pa10cal's help does not name its shipped default robot"; exit 1; }
if grep -q "$tmp/prefix/share" <("$tmp/prefix/bin/pa10cal" fk --help); then echo "FAIL: the help shows a machine path"; exit 1; fi
sed -i 's/^name: PA10-7C$/name: PA10-7C-installed-copy/' "$tmp/prefix/share/pa10cal/robots/pa10-7c.yaml"
grep -q "PA10-7C-installed-copy" <(cd / && "$tmp/prefix/bin/pa10cal" fk --joints "$tmp/q.csv") ||
  { echo "FAIL: the installed pa10cal does not default to the installed robot"; exit 1; }
# (into a file: grep -q on the pipe may exit at its first match and, under pipefail, the pipe's
# status would then be strings' SIGPIPE, which the `if` would read as "not found")
strings "$tmp/prefix/bin/pa10cal" "$tmp/prefix/bin/pa10rt" > "$tmp/strings.txt"
if grep -qF "$(cd "$here/../.." && pwd)/robots" "$tmp/strings.txt"; then
  echo "FAIL: an installed program embeds the source directory"; exit 1
fi
echo "install: consumer built with find_package(pa10cal) and ran; installed pa10cal uses $tmp/prefix/share/pa10cal"
