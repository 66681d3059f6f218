#!/bin/sh
# The programs that only apply a model file do not link Ceres (model/ is the runtime library;
# model/training/ with Ceres is gyrocal's): no Ceres, glog or gflags among the shared libraries
# each binary needs (readelf -d NEEDED), nor among what the dynamic loader resolves for it (ldd,
# which also shows the needs of the needs). gyrocal is the control: it must link Ceres, so that a
# check that cannot see Ceres at all fails.
#
#   runtime_deps_test.sh GYROCAL BINARY...
set -eu
gyrocal=$1
shift

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

needs() {  # the NEEDED entries and the resolved libraries of $1, one per line
  readelf -d "$1" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'
  ldd "$1" | awk '{print $1}'
}

pattern='libceres|libglog|libgflags'
needs "$gyrocal" | grep -Eq "$pattern" ||
  fail "$gyrocal does not link Ceres: this check cannot tell a binary with Ceres from one without"
for binary in "$@"; do
  [ -x "$binary" ] || fail "$binary is not an executable"
  if found=$(needs "$binary" | grep -E "$pattern"); then
    fail "$binary needs $(echo "$found" | sort -u | tr '\n' ' ')(it must only apply models)"
  fi
  echo "ok: $(basename "$binary") needs no Ceres ($(readelf -d "$binary" | grep -c NEEDED) libraries)"
done
