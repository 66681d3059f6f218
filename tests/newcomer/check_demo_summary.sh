#!/usr/bin/env bash
# Checks the output of `./run demo` as a newcomer would read it: the demo ended with its summary,
# the summary names the model files and the report, its verdict says that compensated rates
# arrived on CAN and on Modbus (counts > 0), and the three-axis gyro's z arrived compensated on
# both (its z frame and z register counts > 0). Exit 0 if so; else 1, saying what is missing.
#
#   tests/newcomer/check_demo_summary.sh DEMO_OUTPUT_FILE [DEMO_DIR]
set -uo pipefail
log=${1:?usage: check_demo_summary.sh DEMO_OUTPUT_FILE [DEMO_DIR]}
dir=${2:-build/demo}
fail() { echo "newcomer check: $*" >&2; exit 1; }

[ -r "$log" ] || fail "cannot read the demo output $log"
summary=$(sed -n '/^== Summary$/,$p' "$log")
[ -n "$summary" ] || fail "the demo output has no '== Summary' section"
for f in model-improved-elm.json model-ours.json model-stim300-ours.json model-stim300-ours-v2.json \
  heldout-stim300.md results.md report.html; do
  grep -q "$dir/$f" <<<"$summary" || fail "the summary does not name $dir/$f"
  [ -s "$dir/$f" ] || fail "$dir/$f named by the summary is missing or empty"
done
verdict=$(grep -E "^ *verdict:" <<<"$summary" | sed "s/^ *//") || fail "the summary has no verdict line"
re='verdict: compensated rates arrived on CAN \(([0-9]+) frames\) and on Modbus \(([0-9]+) reads\)'
[[ $verdict =~ $re ]] || fail "the verdict is not a success: $verdict"
[ "${BASH_REMATCH[1]}" -gt 0 ] && [ "${BASH_REMATCH[2]}" -gt 0 ] ||
  fail "the verdict counts nothing: $verdict"
can_frames=${BASH_REMATCH[1]} modbus_reads=${BASH_REMATCH[2]}
zcan=$(grep -E "^ *CAN [^ ]+: [0-9]+ z frames" <<<"$summary" | sed "s/^ *//") ||
  fail "the summary counts no z frame on CAN (a line 'CAN ...: N z frames (...)')"
re='z frames \(([0-9]+) compensated'
[[ $zcan =~ $re ]] && [ "${BASH_REMATCH[1]}" -gt 0 ] || fail "no compensated z frame on CAN: $zcan"
can_z=${BASH_REMATCH[1]}
zmodbus=$(grep -E "^ *Modbus [^ ]+: " <<<"$summary" | sed "s/^ *//") ||
  fail "the summary has no Modbus line"
re='([0-9]+) with z compensated'
[[ $zmodbus =~ $re ]] && [ "${BASH_REMATCH[1]}" -gt 0 ] ||
  fail "no Modbus read with z compensated: $zmodbus"
echo "newcomer check: ok ($can_frames compensated CAN frames, $modbus_reads compensated Modbus" \
  "reads; z: $can_z compensated CAN frames, ${BASH_REMATCH[1]} Modbus reads)"
