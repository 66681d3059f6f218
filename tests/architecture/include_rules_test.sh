#!/bin/sh
# The include rules of docs/architecture.md, checked on the source tree: every #include "..." of a
# folder names a folder that folder may use. A folder missing here fails the check, so that a new
# folder gets its rule.
#
#   include_rules_test.sh SOURCE_DIR
set -eu
cd "$1"

allowed() {  # the folders (prefixes) a source folder may include, besides itself
  case "$1" in
    base) echo "base/" ;;
    posix) echo "base/ posix/" ;;
    model) echo "base/ model/" ;;  # and not model/training/: checked below
    model/training) echo "base/ model/" ;;
    protocol) echo "base/ protocol/" ;;
    config) echo "base/ posix/ protocol/ config/" ;;
    # calib/'s rooms (docs/architecture.md, "calib/ and its rooms"): each room may include itself
    # (added below), the project folders named here and the rooms below it; no cycle.
    calib/io | calib/allan | calib/baselines) echo "base/" ;;
    calib/sim) echo "base/ protocol/ model/ calib/io/" ;;
    calib/recording) echo "base/ protocol/ calib/io/" ;;
    calib/stream) echo "base/ posix/ protocol/" ;;
    calib/evaluation) echo "base/ protocol/ model/ calib/io/ calib/baselines/ calib/sim/ calib/recording/" ;;
    calib/report) echo "base/ posix/ protocol/ model/ calib/allan/ calib/evaluation/" ;;
    calib/cli) echo "base/ posix/ protocol/ model/ calib/" ;;
    gateway) echo "base/ posix/ protocol/ model/ config/ gateway/" ;;
    *) return 1 ;;
  esac
}

failures=0
calib_rooms=$(git ls-files 'calib/*.hpp' 'calib/*.cpp' 2>/dev/null | sed 's#/[^/]*$##' | sort -u)
for folder in base posix model model/training protocol config $calib_rooms gateway; do
  prefixes=$(allowed "$folder") || { echo "FAIL: folder $folder/ has no include rule here" >&2; failures=$((failures + 1)); continue; }
  case "$folder" in calib/*) prefixes="$prefixes $folder/" ;; esac
  for file in "$folder"/*.hpp "$folder"/*.cpp; do
    [ -e "$file" ] || continue
    for included in $(sed -n 's/^#include "\([^"]*\)".*/\1/p' "$file"); do
      ok=0
      for p in $prefixes; do
        case "$included" in "$p"*) ok=1 ;; esac
      done
      # The runtime model and the daemon never include the training library.
      case "$folder:$included" in
        model:model/training/* | gateway:model/training/*) ok=0 ;;
      esac
      if [ "$ok" -eq 0 ]; then
        echo "FAIL: $file includes \"$included\" ($folder/ may use: $prefixes)" >&2
        failures=$((failures + 1))
      fi
    done
  done
done
for folder in $(git ls-files '*.hpp' '*.cpp' 2>/dev/null | sed -n 's#^\([a-z_]*\)/[^/]*$#\1#p' | sort -u); do
  case "$folder" in bench | tests) continue ;; esac
  allowed "$folder" >/dev/null || { echo "FAIL: folder $folder/ has no include rule here" >&2; failures=$((failures + 1)); }
done
[ "$failures" -eq 0 ] || exit 1
echo "ok: every include follows docs/architecture.md"
