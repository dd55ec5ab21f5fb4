#!/usr/bin/env bash
# Fetches Debian 12's own kernel (linux-image-amd64's current image) for the QEMU guest and keeps
# only what the vcan tests boot: vmlinuz and the modules for virtio, 9p (the host's filesystem
# as the guest's root) and CAN (can, can-raw, can-dev, vcan). Idempotent; prints the folder.
#   vcan/scripts/guest-kernel.sh [DIR]     (default /var/cache/pa10cal/guest-kernel)
set -euo pipefail
dir=${1:-${PA10_GUEST_KERNEL_DIR:-/var/cache/pa10cal/guest-kernel}}
if [ -f "$dir/vmlinuz" ] && [ -f "$dir/modules.list" ]; then echo "$dir"; exit 0; fi
pkg=$(apt-cache depends linux-image-amd64 2>/dev/null | sed -n 's/^ *Depends: \(linux-image-[0-9][^ ]*-amd64\)$/\1/p' | head -1)
if [ -z "$pkg" ]; then
  apt-get update -qq >&2
  pkg=$(apt-cache depends linux-image-amd64 | sed -n 's/^ *Depends: \(linux-image-[0-9][^ ]*-amd64\)$/\1/p' | head -1)
fi
[ -n "$pkg" ] || { echo "guest-kernel: no linux-image-*-amd64 in the package lists" >&2; exit 1; }
kv=${pkg#linux-image-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
chmod 777 "$tmp"  # apt's download user (_apt) writes here
(cd "$tmp" && apt-get download "$pkg" >&2)
deb=$(ls "$tmp"/*.deb)
# In load order (each after what it needs; modules.dep of the 6.1 image).
mods=(drivers/virtio/virtio_ring drivers/virtio/virtio drivers/virtio/virtio_pci_legacy_dev drivers/virtio/virtio_pci_modern_dev
      drivers/virtio/virtio_pci fs/netfs/netfs fs/fscache/fscache net/9p/9pnet net/9p/9pnet_virtio fs/9p/9p
      drivers/net/can/dev/can-dev drivers/net/can/vcan net/can/can net/can/can-raw)
paths=("./boot/vmlinuz-$kv")
for m in "${mods[@]}"; do paths+=("./lib/modules/$kv/kernel/$m.ko"); done
mkdir -p "$tmp/x"
dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$tmp/x" "${paths[@]}"
mkdir -p "$dir.new/modules"
cp "$tmp/x/boot/vmlinuz-$kv" "$dir.new/vmlinuz"
: > "$dir.new/modules.list"
for m in "${mods[@]}"; do
  cp "$tmp/x/lib/modules/$kv/kernel/$m.ko" "$dir.new/modules/"
  echo "$(basename "$m").ko" >> "$dir.new/modules.list"
done
echo "$kv" > "$dir.new/version"
rm -rf "$dir"
mkdir -p "$(dirname "$dir")"
mv "$dir.new" "$dir"
echo "guest-kernel: $pkg in $dir" >&2
echo "$dir"
