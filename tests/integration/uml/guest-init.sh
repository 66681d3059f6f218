#!/bin/sh
# PID 1 of the User-Mode Linux guest that run-in-uml.sh boots; not meant to be run by hand.
#
# The guest's root file system is the host's / (hostfs), so every path is the host's path and
# every file written here is written on the host. Parameters come from the kernel command line,
# which the kernel hands to init as environment variables:
#   gyrogate_uml_run      the per-run directory: command.sh (what to run) is read from it, and
#                         setup.log, output, exit-code (or setup-failed) are written to it
#   gyrogate_uml_timeout  seconds the command may take before it is killed (exit code 124)
# The guest then mounts proc, sysfs, devpts and a private /run, brings lo up, loads the CAN
# modules of the running guest kernel (can, can-raw, can-dev, vcan) and the tbf qdisc, creates
# vcan0 and vcan1 (CAN FD MTU 72, up), runs command.sh and powers off. PID 1 must never exit
# (the kernel would panic), so every path ends in finish.
export PATH=/usr/sbin:/usr/bin:/sbin:/bin
export LC_ALL=C

run=${gyrogate_uml_run:-}
limit=${gyrogate_uml_timeout:-60}

# Powering off must only ever happen in the guest. Should linux.uml die under this shell, the
# shell would go on running natively on the host (run-in-uml.sh contains that with a PID
# namespace; this is the second line of defence): there, uname names the host's kernel and
# /run is the host's, without the marker.
guest_kernel=$(uname -r)
marker=
in_guest() {
  [ "$(uname -r)" = "$guest_kernel" ] && { [ -z "$marker" ] || [ -f "$marker" ]; }
}
# Power off through the kernel (sysrq o) rather than poweroff(8), which would write a shutdown
# record into the host's /var/log/wtmp. hostfs caches writes: sync first.
finish() {
  sync
  in_guest || exit 1
  echo o >/proc/sysrq-trigger 2>/dev/null
  sleep 5
  in_guest && poweroff -f >/dev/null 2>&1
  sleep 30
}
say() {
  up=
  read -r up _ </proc/uptime 2>/dev/null
  echo "guest [${up:-?} s]: $*" >>"$run/setup.log"
}
die() {
  say "FAILED: $*"
  echo "$*" >"$run/setup-failed"
  finish
}
step() {
  say "+ $*"
  "$@" >>"$run/setup.log" 2>&1 || die "'$*' failed with exit code $?"
}

if [ -z "$run" ] || [ ! -d "$run" ]; then
  echo "guest-init: no run directory (gyrogate_uml_run='$run'): boot through run-in-uml.sh" >&2
  finish
fi

# mount(8) is set-uid root. When the caller is not root, linux.uml runs in a user namespace in
# which the host's root owns nothing: the guest sees root's files as owned by the overflow user
# 65534, and exec'ing mount would turn the guest's root into that user ("must be superuser to
# use mount"). Started through the dynamic loader, the set-uid bit does not apply. The loader is
# the one mount(8) names as its interpreter (ldd's line with an absolute path: x86-64's
# /lib64/ld-linux-x86-64.so.2 here), not one spelled for one architecture.
loader=$(ldd /usr/bin/mount 2>/dev/null | awk '$1 ~ /^\// { print $1; exit }')
mnt() {
  if [ -u /usr/bin/mount ] && [ "$(stat -c %u /usr/bin/mount)" != 0 ] && [ -x "$loader" ]; then
    "$loader" /usr/bin/mount "$@"
  else
    mount "$@"
  fi
}

step mnt -t proc proc /proc
step mnt -t sysfs sysfs /sys
step mkdir -p /dev/pts
step mnt -t devpts -o ptmxmode=0666 devpts /dev/pts
step mnt -t tmpfs tmpfs /run
marker=/run/gyrogate-uml-guest
step touch "$marker"
step ip link set lo up

kernel=$guest_kernel
modules=/usr/lib/uml/modules/$kernel/kernel
[ -d "$modules" ] ||
  die "no modules for the guest kernel $kernel in $modules (reinstall the package user-mode-linux)"
for m in net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko \
  drivers/net/can/vcan.ko net/sched/sch_tbf.ko; do
  step insmod "$modules/$m"
done
for dev in vcan0 vcan1; do
  step ip link add dev "$dev" type vcan
  step ip link set "$dev" mtu 72
  step ip link set "$dev" up
done
say "ready: kernel $kernel, vcan0 and vcan1 up (mtu 72); running the command (limit ${limit} s)"

timeout -k 5 "$limit" /bin/bash "$run/command.sh" </dev/null >"$run/output" 2>&1
code=$?
echo "$code" >"$run/exit-code.partial" && mv "$run/exit-code.partial" "$run/exit-code"
finish
