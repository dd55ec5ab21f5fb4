# Sourced by run-in-qemu.sh and run-in-uml.sh: the command file the guest's init runs
# (guest-init.sh), in the caller's folder, with the caller's PA10_* settings (PA10_VCAN_CYCLE_US,
# PA10_SOAK_FAULTS, ...: the guest's init starts with an empty environment) and the guest's kind
# in PA10_GUEST.
#   write_guest_cmd FILE KIND COMMAND
write_guest_cmd() {
  {
    local v
    for v in $(compgen -e | grep '^PA10_' | grep -v -x -E 'PA10_GUEST|PA10_IN_GUEST|PA10_GUEST_TMP'); do
      printf 'export %s=%q\n' "$v" "${!v}"
    done
    echo "export HOME=/root PA10_IN_GUEST=1 PA10_GUEST=$2"
    echo "cd '$PWD'"
    echo "$3"
  } > "$1"
}
