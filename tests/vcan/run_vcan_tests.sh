#!/usr/bin/env bash
# Integration tests over a real vcan0 (run by vcan/scripts/run-in-uml.sh, natively or in UML):
# driver (pa10cal drive) and controller emulator as separate processes, candump recording.
#   tests/vcan/run_vcan_tests.sh BUILD_DIR
set -u
B=$(cd "$1" && pwd)
T=$(mktemp -d /tmp/pa10-vcan.XXXXXX)
PA10CAL=$B/tools/pa10cal
EMU=$B/vcan/pa10-controller-emulator
CHECK=$B/tests/pa10_capture_check
pass=0
fail=0
ok() { echo "PASS: $*"; pass=$((pass + 1)); }
ko() { echo "FAIL: $*"; fail=$((fail + 1)); }
state() { sed -n "s/^$2=//p" "$1"; }
start_emulator() {  # $1 state file
  # The controller is its own hardware: it gets the guest's CPU first (SCHED_FIFO 30), the
  # driver next (20, as pa10rt would ask for), candump and the rest last.
  chrt -f 30 "$EMU" --can vcan0 --state-file "$1" > "$1.log" 2>&1 &
  EMU_PID=$!
  sleep 0.3
}
stop_emulator() { kill -TERM "$EMU_PID" 2>/dev/null; wait "$EMU_PID" 2>/dev/null; }

echo "== 1. bring-up, 10 s motion at 2 ms, shutdown; candump capture"
chrt -f 10 candump -L vcan0 > "$T/motion.log" &
DUMP=$!
start_emulator "$T/emu1.state"
chrt -f 20 "$PA10CAL" drive --can vcan0 --seconds 10 > "$T/drive1.log" 2>&1
rc=$?
sleep 0.1
kill "$DUMP"; wait "$DUMP" 2>/dev/null
stop_emulator
cat "$T/drive1.log"
[ $rc -eq 0 ] && ok "drive ran 10 s without fault" || ko "drive exited $rc"
"$CHECK" motion "$T/motion.log" && ok "capture: ids, counts, period, gaps" || ko "capture check"
[ "$(state "$T/emu1.state" state)" = "switch-on-disabled" ] && [ "$(state "$T/emu1.state" brake)" = 1 ] \
  && ok "emulator ends servo-off with brakes" || ko "emulator final state $(state "$T/emu1.state" state)"

echo "== 2. watchdog: the driver process is killed mid-motion"
chrt -f 10 candump -L vcan0 > "$T/watchdog.log" &
DUMP=$!
start_emulator "$T/emu2.state"
chrt -f 20 "$PA10CAL" drive --can vcan0 --seconds 10 > "$T/drive2.log" 2>&1 &
DRV=$!
sleep 2
kill -KILL "$DRV"; wait "$DRV" 2>/dev/null
sleep 0.2
kill "$DUMP"; wait "$DUMP" 2>/dev/null
stop_emulator
cat "$T/emu2.state"
[ "$(state "$T/emu2.state" state)" = "fault" ] && [ "$(state "$T/emu2.state" last_error)" = "command-timeout" ] \
  && [ "$(state "$T/emu2.state" brake)" = 1 ] && ok "emulator braked on the watchdog" || ko "emulator state after kill"
r=$(state "$T/emu2.state" watchdog_reaction_us)
[ -n "$r" ] && [ "$r" -gt 0 ] && [ "$r" -le 8500 ] && ok "watchdog reaction ${r} us (emulator clock)" || ko "watchdog reaction '$r' us"
"$CHECK" watchdog "$T/watchdog.log" && ok "capture: watchdog reaction" || ko "capture watchdog check"

echo "== 3. fault injection over the bus (cansend to the emulator's test hook 0x601)"
# kind count_lo count_hi param_lo param_hi : expected driver fault name
while read -r kind count param expect; do
  start_emulator "$T/emu3-$kind.state"
  chrt -f 20 "$PA10CAL" drive --can vcan0 --seconds 4 > "$T/drive3-$kind.log" 2>&1 &
  DRV=$!
  sleep 1.5
  cansend vcan0 "601#$(printf '%02X%02X%02X%02X%02X000000' "$kind" $((count & 255)) $((count >> 8)) $((param & 255)) $((param >> 8)))"
  wait "$DRV"
  rc=$?
  sleep 0.1
  stop_emulator
  line=$(grep FAULT "$T/drive3-$kind.log")
  echo "  kind $kind: $line"
  if [ $rc -eq 1 ] && echo "$line" | grep -q "FAULT $expect"; then ok "fault kind $kind reported as $expect"; else ko "fault kind $kind: rc $rc, '$line'"; fi
  sp=$(state "$T/emu3-$kind.state" speed_rad_s)
  [ "$(state "$T/emu3-$kind.state" brake)" = 1 ] && [ "$sp" = 0 ] && ok "fault kind $kind: arm held" || ko "fault kind $kind: brake $(state "$T/emu3-$kind.state" brake) speed $sp"
done <<'CASES'
1 5 0 feedback-timeout
2 40 30 late-feedback
3 1 0 wrong-dlc
4 10 0 feedback-timeout
5 0 0 feedback-timeout
6 1 0 out-of-range
7 1 0 sequence-gap
CASES

rm -rf "$T"
echo "vcan integration: $pass passed, $fail failed"
[ $fail -eq 0 ]
