#!/usr/bin/env bash
# Runs a shell command against a real vcan0 inside user-mode Linux (Debian's linux.uml with its
# CAN modules), with the host filesystem as the guest's root. Exit status = the command's; 77
# when this host's UML cannot start a guest (run-with-vcan.sh then boots QEMU instead).
#   vcan/scripts/run-in-uml.sh 'cd build && ctest -L vcan'
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cmd="$*"
if [ -z "$cmd" ]; then echo "usage: $0 COMMAND..." >&2; exit 2; fi
UML=${PA10_UML:-/usr/bin/linux.uml}
if [ ! -x "$UML" ]; then echo "run-in-uml: SKIPPED: $UML missing (apt-get install user-mode-linux)" >&2; exit 77; fi
work=$(mktemp -d /tmp/pa10-uml.XXXXXX)
cmdfile="$work/cmd.sh"
. "$here/guest-cmd.sh"
write_guest_cmd "$cmdfile" uml "$cmd"
echo "run-in-uml: booting $UML (mem=${PA10_UML_MEM:-768M}) for: $cmd"
# The guest's console goes to our stdout; stdin is closed so CI without a terminal works.
# The host's RT throttling (95 % per second by default) would freeze the SCHED_FIFO guest for up to
# 50 ms a second; it is switched off while the guest runs and restored afterwards.
rt=/proc/sys/kernel/sched_rt_runtime_us
rt_saved=$(cat "$rt" 2>/dev/null || true)
if [ -n "$rt_saved" ] && [ "$rt_saved" != -1 ] && echo -1 > "$rt" 2>/dev/null; then
  trap 'echo "$rt_saved" > "$rt"' EXIT
fi
# The guest runs SCHED_FIFO on the host when allowed (PA10_UML_HOST_PRIO, "none" = normal).
prio=${PA10_UML_HOST_PRIO:-20}
host_chrt=""
if [ "$prio" != none ] && chrt -f "$prio" true 2>/dev/null; then host_chrt="chrt -f $prio"; fi
timeout "${PA10_UML_TIMEOUT:-2400}" $host_chrt "$UML" mem=${PA10_UML_MEM:-768M} rootfstype=hostfs rw \
  ${PA10_UML_EXTRA:-} init="$here/guest-init.sh" pa10cmd="$cmdfile" quiet loglevel=1 con=null con0=fd:0,fd:1 </dev/null 2>&1 | \
  sed -u 's/\r$//' | tee "$work/console.log" | \
  grep --line-buffered -v -E '^(Core dump|\s+(soft|hard) -|Adding .* bytes to physical memory|Checking|Powering off|reboot: System halted|$)' || true
if [ ! -f "$cmdfile.rc" ]; then
  # Debian 12's UML (6.1) cannot restore a guest process's registers on a host whose XSAVE area
  # is larger than the one it was built for (AMX: Sapphire Rapids and later); the host answers
  # EFAULT and the guest's init dies before it runs anything. That is this machine, not the
  # project: exit 77, which CTest reports as skipped (SKIP_RETURN_CODE), with the reason.
  # (quiet boot: the panic's stack shows it, "Attempted to kill init" in put_fp_registers.)
  if grep -q "ptrace set fp regs failed" "$work/console.log" ||
     { grep -q "Attempted to kill init" "$work/console.log" && grep -q "put_fp_registers" "$work/console.log"; }; then
    amx=""
    grep -q -w amx_tile /proc/cpuinfo 2>/dev/null && amx=" (this CPU has AMX tile state)"
    echo "run-in-uml: SKIPPED: this host's user-mode Linux cannot start a guest process: 'ptrace set fp regs failed'$amx." >&2
    echo "run-in-uml: Debian 12's linux.uml 6.1 does not handle the host's XSAVE area size; run on a host without AMX or with kernel CAN (vcan)." >&2
    rm -rf "$work"
    exit 77
  fi
  echo "run-in-uml: the guest wrote no exit status (crashed or timed out)" >&2
  rm -rf "$work"
  exit 4
fi
rc=$(cat "$cmdfile.rc")
rm -rf "$work"
echo "run-in-uml: exit status $rc"
exit "$rc"
