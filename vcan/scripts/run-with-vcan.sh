#!/usr/bin/env bash
# Runs a shell command against a real vcan0, on whatever host this is:
#   1. natively, when this kernel has CAN (and vcan0 exists or may be created);
#   2. else inside QEMU (TCG: no KVM needed) booting Debian's own kernel, the host's filesystem
#      over 9p (vcan/scripts/run-in-qemu.sh);
#   3. else, where QEMU or its kernel is missing, inside user-mode Linux (Debian's linux.uml, the
#      host's filesystem through hostfs; vcan/scripts/run-in-uml.sh). UML boots on fewer hosts
#      (Debian 12's UML 6.1 panics where the XSAVE area holds AMX state) and, with one core
#      of the host kept busy, its soak measured a third of the points and 9 % spontaneous stops
#      where QEMU's passed (docs/can-protocol.md).
# PA10_GUEST=native|qemu|uml forces one. Exit status = the command's; 77 (CTest: skipped) only
# when none of them can run here, with every reason printed.
#   vcan/scripts/run-with-vcan.sh 'cd build && ctest -L vcan'
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cmd="$*"
if [ -z "$cmd" ]; then echo "usage: $0 COMMAND..." >&2; exit 2; fi
native_can() {
  ip link show vcan0 >/dev/null 2>&1 && return 0
  modprobe vcan 2>/dev/null && ip link add dev vcan0 type vcan 2>/dev/null && ip link set up vcan0 2>/dev/null
}
guest=${PA10_GUEST:-auto}
if [ "$guest" = native ] || { [ "$guest" = auto ] && native_can; }; then
  echo "run-with-vcan: kernel has CAN, running natively on vcan0"
  bash -c "$cmd"
  exit $?
fi
if [ "$guest" = auto ] || [ "$guest" = qemu ]; then
  "$here/run-in-qemu.sh" "$cmd"
  rc=$?
  if [ $rc -ne 77 ] || [ "$guest" = qemu ]; then exit $rc; fi
  echo "run-with-vcan: QEMU cannot run here; trying user-mode Linux" >&2
fi
"$here/run-in-uml.sh" "$cmd"
rc=$?
[ $rc -eq 77 ] && echo "run-with-vcan: SKIPPED: no kernel CAN, and neither QEMU nor user-mode Linux can boot a guest here (reasons above)" >&2
exit $rc
