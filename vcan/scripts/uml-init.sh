#!/bin/sh
# init of the user-mode Linux guest (run as PID 1 by linux.uml init=...): mounts, loads the CAN
# modules, creates vcan0, runs the command in $PA10_UML_CMD_FILE, writes its exit status to
# $PA10_UML_RC_FILE, powers off. The host's filesystem is the guest's root (hostfs).
PATH=/usr/sbin:/usr/bin:/sbin:/bin
export PATH
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t tmpfs tmp /dev/shm 2>/dev/null
# A guest-private tmpfs for logs and captures: writing them through hostfs blocks the whole
# (single-threaded) UML kernel for milliseconds at a time.
mkdir -p /tmp/pa10-guest && mount -t tmpfs -o size=256m guest /tmp/pa10-guest && export PA10_GUEST_TMP=/tmp/pa10-guest
mount -t devpts devpts /dev/pts 2>/dev/null
CMDFILE=$(cat /proc/cmdline | tr ' ' '\n' | sed -n 's/^pa10cmd=//p')
RCFILE="$CMDFILE.rc"
KV=$(uname -r)
M=/usr/lib/uml/modules/$KV/kernel
rc=0
for mod in drivers/net/can/dev/can-dev.ko net/can/can.ko net/can/can-raw.ko drivers/net/can/vcan.ko; do
  insmod "$M/$mod" || { echo "uml-init: insmod $mod failed"; rc=90; }
done
[ $rc -eq 0 ] || dmesg | tail -5
ip link set lo up
# No RT throttling: the emulated controller and the driver run SCHED_FIFO (a real controller has
# its own CPU); the default 95 % budget would freeze them for 50 ms every second.
echo -1 > /proc/sys/kernel/sched_rt_runtime_us 2>/dev/null
if [ $rc -eq 0 ]; then
  ip link add dev vcan0 type vcan && ip link set up vcan0 || rc=91
fi
if [ $rc -eq 0 ]; then
  cd "$(dirname "$CMDFILE")"
  sh "$CMDFILE"
  rc=$?
fi
echo "$rc" > "$RCFILE"
sync
poweroff -f
