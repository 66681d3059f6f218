#!/bin/sh
# config/gyrogate.service: `systemd-analyze verify` finds nothing to say, and the sandbox's
# exposure (`systemd-analyze security --offline=yes`) is at most a threshold.
#
#   systemd_unit_test.sh UNIT GYROGATE_BINARY [MAX_EXPOSURE]     (default 2.0; measured 1.9)
#
# verify checks that ExecStart's program exists and is executable; the unit names the installed
# /usr/bin/gyrogate, so the check runs on a copy whose ExecStart is the freshly built binary (the
# only line that differs). Needs systemd-analyze (Debian package systemd); no running systemd.
set -eu
unit=$1
binary=$2
max_exposure=${3:-2.0}

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

command -v systemd-analyze >/dev/null 2>&1 ||
  fail "systemd-analyze not found (Debian package systemd: apt-get install systemd)"
[ -x "$binary" ] || fail "$binary is not an executable (build the gyrogate target first)"

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
copy="$tmp/gyrogate.service"
sed "s|^ExecStart=/usr/bin/gyrogate |ExecStart=$binary |" "$unit" >"$copy"
[ "$(diff "$unit" "$copy" | grep -c '^[<>]')" -eq 2 ] ||
  fail "expected exactly one line 'ExecStart=/usr/bin/gyrogate ...' in $unit"

if ! out=$(systemd-analyze verify --man=no "$copy" 2>&1); then
  fail "systemd-analyze verify failed:
$out"
fi
[ -z "$out" ] || fail "systemd-analyze verify has remarks:
$out"
echo "systemd-analyze verify: no remarks"

report=$(systemd-analyze security --offline=yes --no-pager "$copy" 2>&1) ||
  true # exits non-zero above its own default threshold; the score is checked below
score=$(printf '%s\n' "$report" |
  sed -n 's/.*Overall exposure level for gyrogate\.service: \([0-9][0-9.]*\).*/\1/p')
[ -n "$score" ] || fail "no exposure level in the output of systemd-analyze security:
$report"
echo "systemd-analyze security: exposure $score (at most $max_exposure)"
awk -v s="$score" -v m="$max_exposure" 'BEGIN { exit !(s + 0 <= m + 0) }' ||
  fail "exposure $score is above $max_exposure:
$report"

# The settings the sandbox rests on, each present once (a typo would only lower the score).
for setting in 'NoNewPrivileges=yes' 'ProtectSystem=strict' 'CapabilityBoundingSet=' \
  'DevicePolicy=closed' 'DeviceAllow=char-ttyUSB rw' 'DeviceAllow=char-ttyS rw' \
  'DeviceAllow=char-ttyACM rw' 'ReadWritePaths=/etc/gyrogate /var/lib/gyrogate' \
  'DeviceAllow=char-ttySC rw' 'RestrictAddressFamilies=AF_UNIX AF_INET AF_CAN AF_NETLINK' \
  'SystemCallFilter=@system-service' 'UMask=0027' 'RestrictRealtime=no' 'LimitRTPRIO=50' \
  'Type=notify' 'NotifyAccess=main'; do
  [ "$(grep -c -x -F "$setting" "$unit")" -eq 1 ] || fail "$unit: expected the line '$setting' once"
done
# The serial-to-CAN thread under SCHED_FIFO by default, at the priority RLIMIT_RTPRIO allows.
grep -q '^ExecStart=/usr/bin/gyrogate .*--realtime-priority 50\( \|$\)' "$unit" ||
  fail "$unit: ExecStart should start the daemon with --realtime-priority 50 (LimitRTPRIO=50)"
# Supervision: a watchdog the daemon feeds (WatchdogSec= of a few seconds: long enough for a
# loaded box, short enough to restart a hung serial thread soon), and a restart when it fires.
grep -q '^WatchdogSec=[1-9][0-9]*s$' "$unit" || fail "$unit: expected WatchdogSec=<seconds>s"
grep -q '^Restart=on-failure$' "$unit" || fail "$unit: expected Restart=on-failure (watchdog restarts)"
# PrivateDevices=yes would hide /dev/ttyUSB0: the serial port would be gone.
! grep -q '^PrivateDevices=yes' "$unit" || fail "$unit: PrivateDevices=yes hides the serial ports"
echo "PASS"
