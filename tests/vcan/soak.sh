# Sourced by run_vcan_tests.sh. The fault soak: campaign passes over vcan0 with the
# controller and tracker emulators as processes while `pa10cal soak` injects faults (CAN drops,
# late answers, corruption, bus-off, out-of-range, wrong sequence; tracker beam breaks, no
# reflector, disconnects). Asserted: every injected fault survived (the soak completes), no
# measurement lost or repeated, and the worst fault -> hold <= 3 cycles, counted in SYNC frames
# of the candump capture (so a stall of the machine cannot shorten or lengthen it).
# The simulated soak's parameters (tests/cli/soak_sim.sh): 100-600 streamed cycles between two
# faults, small moves between 9 nearby grid points. Asserted as there: >= 100 faults, >= 100
# points measured, <= 5 % of the runs stopped without an injected fault, within 5 minutes.
# The soak runs at the suite's cycle, 2 ms natively and in the QEMU guest; under user-mode Linux
# at 5 ms. At 2 ms the points come at about half the rate of the faults (as in the simulated
# soak: 528 points for 1000 faults), so 250 faults are injected there; at 5 ms, 100.
soak() {
  local d=$1 rc c
  c=$CYCLE
  [ "${PA10_GUEST:-}" = uml ] && [ -z "${PA10_VCAN_CYCLE_US:-}" ] && c=5000
  local SOAK_FAULTS
  SOAK_FAULTS=${PA10_SOAK_FAULTS:-$([ "$c" -le 2000 ] && echo 250 || echo 100)}
  # candump at SCHED_FIFO below the emulator and the driver, with a large socket buffer: a
  # capture that loses frames cannot show the fault -> hold times (the check verifies it).
  echo 16777216 > /proc/sys/net/core/rmem_max 2>/dev/null
  chrt -f 10 candump -r 16777216 -L vcan0 > "$d/soak.log" &
  local dump=$!
  CYCLE=$c start_rig "$d" soak
  "$PA10CAL" points --set grid --frame tracker --out "$d/grid.csv" > /dev/null
  { grep -v '^#' "$d/grid.csv" | head -n 9; } > "$d/points.csv"
  chrt -f 20 "$PA10CAL" soak --can vcan0 --cycle-us "$c" --tracker "tcp://127.0.0.1:$PORT" --targets "$d/points.csv" \
    --out "$d/soak.csv" --faults "$SOAK_FAULTS" --seed "${PA10_VCAN_SEED:-1}" --gap-min 100 --gap-max 600 \
    --min-points "${PA10_SOAK_MIN_POINTS:-100}" --max-spontaneous 0.05 --max-seconds 300 2> "$d/soak.err" > "$d/soak.out"
  rc=$?
  kill_rig
  kill "$dump"; wait "$dump" 2>/dev/null
  cat "$d/soak.out"
  tail -c 300 "$d/soak.err" | tr '\r' '\n' | tail -2
  [ $rc -eq 0 ] && ok "soak: $SOAK_FAULTS faults survived, >= ${PA10_SOAK_MIN_POINTS:-100} points, 0 lost or repeated, <= 5 % spontaneous stops (cycle $c us)" \
    || { ko "soak exited $rc"; return 1; }
  "$CHECK" soak "$d/soak.log" && ok "soak capture: worst fault -> hold <= 3 cycles" || { ko "soak capture check"; return 1; }
  return 0
}
