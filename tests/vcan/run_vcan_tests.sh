#!/usr/bin/env bash
# Integration tests over a real vcan0 (run by vcan/scripts/run-in-uml.sh, natively or in UML):
# driver (pa10cal drive) and controller emulator as separate processes, candump recording.
#   tests/vcan/run_vcan_tests.sh BUILD_DIR
#
# Bus cycle: 2 ms natively. Under user-mode Linux 20 ms (PA10_VCAN_CYCLE_US overrides): there a
# bare 7-frame round trip takes 1.3 ms median, and the guest stalls for 15-40 ms (once 140 ms) every few
# tens of seconds (docs/can-protocol.md, "Cycle time under UML"). Every rule is in cycles (watchdog 3,
# missed feedback 3, late feedback 3), so the protocol logic is the same.
#
# Stalls: a scenario whose driver (or emulator) measurably was not scheduled for more than 3
# cycles is repeated, at most 5 attempts; the run prints every repetition and why. Anything else
# that goes wrong fails at once.
set -u
B=$(cd "$1" && pwd)
if [ -n "${PA10_VCAN_CYCLE_US:-}" ]; then
  CYCLE=$PA10_VCAN_CYCLE_US
elif [ "${PA10_GUEST:-}" = uml ]; then
  CYCLE=20000
else
  CYCLE=2000  # natively, and in the QEMU guest (its clock counts instructions: host load cannot stall it)
fi
T=$(mktemp -d "${PA10_GUEST_TMP:-/tmp}/pa10-vcan.XXXXXX")
mkdir -p "$T/soak"
PA10CAL=$B/tools/pa10cal
SRC=$(cd "$(dirname "$0")/../.." && pwd)
EMU=$B/vcan/pa10-controller-emulator
CHECK=$B/tests/pa10_capture_check
pass=0
fail=0
repeats=0
ok() { echo "PASS: $*"; pass=$((pass + 1)); }
ko() { echo "FAIL: $*"; fail=$((fail + 1)); }
state() { sed -n "s/^$2=//p" "$1"; }
echo "vcan integration: bus cycle ${CYCLE} us"
start_emulator() {  # $1 state file
  # The controller is its own hardware: it gets the guest's CPU first (SCHED_FIFO 30), the
  # driver next (20, as pa10rt would ask for), candump and the rest last.
  chrt -f 30 "$EMU" --cycle-us "$CYCLE" --can vcan0 --state-file "$1" > "$1.log" 2>&1 &
  EMU_PID=$!
  sleep 0.3
}
stop_emulator() { kill -TERM "$EMU_PID" 2>/dev/null; wait "$EMU_PID" 2>/dev/null; }
drive() { chrt -f 20 "$PA10CAL" drive --cycle-us "$CYCLE" --can vcan0 "$@"; }
# Longest period the driver measured between its own cycles (us), from its log.
driver_max_period() { sed -n 's/.*period median [0-9.]* us, p99 [0-9.]* us, max \([0-9]*\)\.[0-9]* us.*/\1/p' "$1" | tail -1; }
# 0 when the driver or the emulator was not scheduled for more than 3 cycles.
stalled() {  # $1 driver log (or ""), $2 emulator state file
  local d e
  d=$([ -n "$1" ] && driver_max_period "$1")
  e=$(state "$2" max_tick_gap_us)
  if [ -n "$d" ] && [ "$d" -gt $((3 * CYCLE)) ]; then echo "driver not scheduled for ${d} us"; return 0; fi
  if [ -n "$e" ] && [ "$e" -gt $((3 * CYCLE)) ]; then echo "emulator not scheduled for ${e} us"; return 0; fi
  return 1
}

# Each scenario: run_X ATTEMPT_DIR; returns 0 pass, 1 fail, 2 invalidated by a measured stall.
# PA10_VCAN_ONLY=PATTERN runs only the scenarios whose function name matches (a developer's run).
scenario() {  # NAME FUNCTION
  local name=$1 fn=$2 a rc
  if [ -n "${PA10_VCAN_ONLY:-}" ] && ! [[ $fn =~ $PA10_VCAN_ONLY ]]; then return 0; fi
  for a in 1 2 3 4 5; do
    mkdir -p "$T/$fn.$a"
    "$fn" "$T/$fn.$a"
    rc=$?
    [ $rc -ne 2 ] && return $rc
    repeats=$((repeats + 1))
    echo "REPEAT: $name, attempt $a invalidated by a stall ($(cat "$T/$fn.$a/stall"))"
  done
  ko "$name: stalled in all 5 attempts"
  return 1
}

motion() {
  local d=$1 rc
  chrt -f 10 candump -L vcan0 > "$d/motion.log" &
  local dump=$!
  start_emulator "$d/emu.state"
  drive --seconds 10 > "$d/drive.log" 2>&1
  rc=$?
  sleep 0.1
  kill "$dump"; wait "$dump" 2>/dev/null
  stop_emulator
  cat "$d/drive.log"
  if stalled "$d/drive.log" "$d/emu.state" > "$d/stall"; then return 2; fi
  local bad=0
  [ $rc -eq 0 ] && ok "drive ran 10 s without fault" || { ko "drive exited $rc"; bad=1; }
  "$CHECK" motion "$d/motion.log" "$CYCLE" 10 && ok "capture: ids, counts, period, gaps" || { ko "capture check"; bad=1; }
  [ "$(state "$d/emu.state" state)" = "switch-on-disabled" ] && [ "$(state "$d/emu.state" brake)" = 1 ] \
    && ok "emulator ends servo-off with brakes" || { ko "emulator final state $(state "$d/emu.state" state), last error $(state "$d/emu.state" last_error)"; bad=1; }
  return $bad
}

watchdog() {
  local d=$1
  chrt -f 10 candump -L vcan0 > "$d/watchdog.log" &
  local dump=$!
  start_emulator "$d/emu.state"
  # (Not through the drive() function: its background subshell would be killed, not pa10cal.)
  chrt -f 20 "$PA10CAL" drive --cycle-us "$CYCLE" --can vcan0 --seconds 30 > "$d/drive.log" 2>&1 &
  local drv=$!
  sleep 2
  kill -KILL "$drv"; wait "$drv" 2>/dev/null
  sleep 0.3
  kill "$dump"; wait "$dump" 2>/dev/null
  stop_emulator
  cat "$d/emu.state"
  if stalled "" "$d/emu.state" > "$d/stall"; then return 2; fi
  local bad=0
  [ "$(state "$d/emu.state" state)" = "fault" ] && [ "$(state "$d/emu.state" last_error)" = "command-timeout" ] \
    && [ "$(state "$d/emu.state" brake)" = 1 ] && ok "emulator braked on the watchdog" || { ko "emulator state after kill"; bad=1; }
  local r
  r=$(state "$d/emu.state" watchdog_reaction_us)
  # 3 cycles without a command trip on the 4th tick after the last command.
  [ -n "$r" ] && [ "$r" -gt 0 ] && [ "$r" -le $((4 * CYCLE + 500)) ] && ok "watchdog reaction ${r} us = $((r * 100 / CYCLE))/100 cycles (emulator clock)" \
    || { ko "watchdog reaction '$r' us"; bad=1; }
  "$CHECK" watchdog "$d/watchdog.log" "$CYCLE" && ok "capture: watchdog reaction" || { ko "capture watchdog check"; bad=1; }
  return $bad
}

# kind count param expected-driver-fault (param of the delay: x 100 us, 1.5 cycles)
FAULT_KIND=0
FAULT_COUNT=0
FAULT_PARAM=0
FAULT_EXPECT=""
fault() {
  local d=$1 rc
  start_emulator "$d/emu.state"
  drive --seconds 6 > "$d/drive.log" 2>&1 &
  local drv=$!
  sleep 1.5
  cansend vcan0 "1F0A1001#$(printf '%02X%02X%02X%02X%02X000000' "$FAULT_KIND" $((FAULT_COUNT & 255)) $((FAULT_COUNT >> 8)) \
    $((FAULT_PARAM & 255)) $((FAULT_PARAM >> 8)))"
  wait "$drv"
  rc=$?
  sleep 0.1
  stop_emulator
  local line
  line=$(grep FAULT "$d/drive.log")
  echo "  kind $FAULT_KIND: $line"
  if stalled "$d/drive.log" "$d/emu.state" > "$d/stall"; then return 2; fi
  local bad=0
  if [ $rc -eq 1 ] && echo "$line" | grep -q "FAULT $FAULT_EXPECT"; then ok "fault kind $FAULT_KIND reported as $FAULT_EXPECT"; else
    ko "fault kind $FAULT_KIND: rc $rc, '$line'"; bad=1; fi
  local sp
  sp=$(state "$d/emu.state" speed_rad_s)
  [ "$(state "$d/emu.state" brake)" = 1 ] && [ "$sp" = 0 ] && ok "fault kind $FAULT_KIND: arm held" \
    || { ko "fault kind $FAULT_KIND: brake $(state "$d/emu.state" brake) speed $sp"; bad=1; }
  return $bad
}

echo "== 1. bring-up, 10 s motion, shutdown; candump capture"
scenario "motion" motion
echo "== 2. watchdog: the driver process is killed mid-motion"
scenario "watchdog" watchdog
echo "== 3. fault injection over the bus (cansend to the emulators' test hook, 29-bit id 1F0A1001)"
while read -r FAULT_KIND FAULT_COUNT FAULT_PARAM FAULT_EXPECT; do
  [ "$FAULT_PARAM" = delay ] && FAULT_PARAM=$((15 * CYCLE / 1000))
  scenario "fault kind $FAULT_KIND" fault
done <<'CASES'
1 5 0 feedback-timeout
2 40 delay late-feedback
3 1 0 wrong-dlc
4 10 0 feedback-timeout
5 0 0 feedback-timeout
6 1 0 out-of-range
7 1 0 sequence-gap
CASES

echo "== 4. campaign over vcan0, controller and tracker emulators as processes, killed and resumed"
. "$(dirname "$0")/campaign_resume.sh"
scenario "campaign kill/resume" campaign_resume
scenario "campaign kill/resume, three reflectors per point" campaign_resume_smr3
scenario "campaign kill/resume, a 6-DoF probe" campaign_resume_tmac
echo "== 5. soak: injected faults during campaign passes"
. "$(dirname "$0")/soak.sh"
[ -z "${PA10_VCAN_ONLY:-}" ] && { soak "$T/soak" || true; }

rm -rf "$T"
echo "vcan integration: $pass passed, $fail failed, $repeats attempts repeated after a measured stall (cycle ${CYCLE} us)"
[ $fail -eq 0 ]
