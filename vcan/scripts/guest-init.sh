#!/bin/sh
# init of the guest kernel that runs the vcan tests, as PID 1: under user-mode Linux (linux.uml
# init=..., the host's filesystem as root through hostfs) or under QEMU (started by the
# initramfs's /init after switch_root onto the host's filesystem over 9p, the modules already
# loaded). Mounts, loads the CAN modules, creates vcan0, runs the command file named by pa10cmd=
# on the kernel command line, writes its exit status beside it (.rc), powers off.
PATH=/usr/sbin:/usr/bin:/sbin:/bin
export PATH
# (Under QEMU the initramfs mounted the guest's own /proc, /sys and /dev already: mounting /proc
# and /sys once more is harmless. Under UML the hostfs root shows the host's /proc until then.)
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
if [ ! -d /sys/module/vcan ]; then  # (QEMU: the initramfs loaded them)
  for mod in drivers/net/can/dev/can-dev.ko net/can/can.ko net/can/can-raw.ko drivers/net/can/vcan.ko; do
    insmod "$M/$mod" || { echo "guest-init: insmod $mod failed"; rc=90; }
  done
fi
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
# (QEMU without ACPI power-off: -no-reboot makes the reboot an exit.)
reboot -f
