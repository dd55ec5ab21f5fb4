#!/usr/bin/env bash
# Runs a shell command against a real vcan0 inside QEMU (software emulation, TCG: no KVM needed)
# booting Debian 12's own kernel (vcan/scripts/guest-kernel.sh fetches it), with the host's
# filesystem as the guest's root over 9p (virtio). For hosts where user-mode Linux cannot boot.
# Exit status = the command's; 77 = QEMU or the kernel is missing (CTest: skipped, reason printed).
#   vcan/scripts/run-in-qemu.sh 'cd build && ctest -L vcan'
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cmd="$*"
if [ -z "$cmd" ]; then echo "usage: $0 COMMAND..." >&2; exit 2; fi
QEMU=${PA10_QEMU:-qemu-system-x86_64}
if ! command -v "$QEMU" > /dev/null; then
  echo "run-in-qemu: SKIPPED: $QEMU missing (apt-get install qemu-system-x86)" >&2; exit 77
fi
BUSYBOX=${PA10_BUSYBOX:-/bin/busybox}  # static (busybox-static): the initramfs has no libc
[ -x "$BUSYBOX" ] || { echo "run-in-qemu: SKIPPED: $BUSYBOX missing (apt-get install busybox-static)" >&2; exit 77; }
command -v cpio > /dev/null || { echo "run-in-qemu: SKIPPED: cpio missing (apt-get install cpio)" >&2; exit 77; }
kdir=${PA10_GUEST_KERNEL_DIR:-/var/cache/pa10cal/guest-kernel}
if [ ! -f "$kdir/vmlinuz" ]; then
  kdir=$("$here/guest-kernel.sh" "$kdir") || { echo "run-in-qemu: SKIPPED: no guest kernel (vcan/scripts/guest-kernel.sh failed)" >&2; exit 77; }
fi
work=$(mktemp -d /tmp/pa10-qemu.XXXXXX)
cmdfile="$work/cmd.sh"
. "$here/guest-cmd.sh"
write_guest_cmd "$cmdfile" qemu "$cmd"
# The initramfs: a static busybox, the modules, and an /init that loads them, mounts the host's
# filesystem (9p over virtio) and hands over to guest-init.sh on it.
ir="$work/initramfs"
mkdir -p "$ir/bin" "$ir/modules" "$ir/proc" "$ir/dev" "$ir/newroot"
cp "$BUSYBOX" "$ir/bin/busybox"
cp "$kdir"/modules/*.ko "$ir/modules/"
cp "$kdir/modules.list" "$ir/modules.list"
cat > "$ir/init" <<INIT
#!/bin/busybox sh
B=/bin/busybox
\$B mount -t proc proc /proc
\$B mount -t devtmpfs dev /dev
for m in \$(\$B cat /modules.list); do \$B insmod /modules/\$m || echo "qemu-init: insmod \$m failed"; done
if ! \$B mount -t 9p -o trans=virtio,version=9p2000.L,msize=524288,cache=${PA10_QEMU_9P_CACHE:-loose} hostroot /newroot; then
  echo "qemu-init: cannot mount the host's filesystem over 9p"; \$B poweroff -f
fi
# The guest's own /proc, /sys and /dev on the new root (the host's, seen over 9p, are not usable).
\$B umount /dev
\$B umount /proc
\$B mount -t proc proc /newroot/proc
\$B mount -t sysfs sys /newroot/sys
\$B mount -t devtmpfs dev /newroot/dev
exec \$B switch_root /newroot /bin/sh "$here/guest-init.sh"
INIT
chmod +x "$ir/init"
(cd "$ir" && find . | cpio -o -H newc --quiet | gzip -1) > "$work/initrd.gz"
# The guest's clock is QEMU's instruction counter (-icount, one CPU): guest time advances 2 ns
# per instruction it executes (shift=1, a 500 MIPS machine) and jumps ahead when the guest idles
# (sleep=off). A host that is loaded or stalls slows the guest down as a whole, wall-clock
# seconds, but no guest process ever sees another one "not scheduled" for it: the protocol's
# 3-cycle rules are tested at the PA10's real 2 ms cycle whatever else the host runs. What this
# does not measure is the host's own real-time behaviour (docs/can-protocol.md).
accel=${PA10_QEMU_ACCEL:--accel tcg -icount shift=1,sleep=off -smp 1}
echo "run-in-qemu: booting Debian's $(cat "$kdir/version" 2>/dev/null) under $QEMU ($accel, ${PA10_QEMU_MEM:-1024}M) for: $cmd"
# Host priority: a nice level above the host's other work (default -10: about 90 % of a busy
# core goes to the guest). Not SCHED_FIFO: QEMU's I/O thread (9p, the console) would starve
# behind its own vCPU threads and the guest would hang (seen: no console output in 8 minutes).
nice_level=${PA10_QEMU_NICE:--10}
host_nice=""
if [ "$nice_level" != none ] && nice -n "$nice_level" true 2>/dev/null; then host_nice="nice -n $nice_level"; fi
t0=$(date +%s)
timeout "${PA10_QEMU_TIMEOUT:-2400}" $host_nice "$QEMU" $accel -m "${PA10_QEMU_MEM:-1024}" -cpu max \
  -display none -monitor none -serial stdio -no-reboot -nic none \
  -kernel "$kdir/vmlinuz" -initrd "$work/initrd.gz" \
  -append "console=ttyS0 quiet loglevel=1 panic=-1 pa10cmd=$cmdfile pa10guest=qemu ${PA10_QEMU_APPEND:-}" \
  -virtfs local,path=/,mount_tag=hostroot,security_model=passthrough,multidevs=remap,id=hostroot </dev/null 2>&1 |
  sed -u 's/\r$//' | tee "$work/console.log" | grep -v -E '^((\[ *[0-9.]+\] )?reboot: (System halted|Power down)|Powering off\.|$)' || true
t1=$(date +%s)
if [ ! -f "$cmdfile.rc" ]; then
  echo "run-in-qemu: the guest wrote no exit status (crashed or timed out after $((t1 - t0)) s); its console:" >&2
  tail -20 "$work/console.log" >&2
  rm -rf "$work"
  exit 4
fi
rc=$(cat "$cmdfile.rc")
rm -rf "$work"
echo "run-in-qemu: exit status $rc ($((t1 - t0)) s in the guest, boot included)"
exit "$rc"
