#!/usr/bin/env bash
# Checks that every #include "layer/..." under src/ points to the file's own layer or one below
# it. The layers, lowest first (each CMake library links only the ones below it):
#   common io report sweep render env distract envapi nn dist world agent replay train api cli
# Usage: check-layers.sh [REPO_ROOT]   -> "include direction ok" or one line per violation, exit 1
#        check-layers.sh --self-test   -> checks that an upward include in a scratch tree is caught
set -euo pipefail

LAYERS=(common io report sweep render env distract envapi nn dist world agent replay train api cli)

rank_of() {
  local i
  for i in "${!LAYERS[@]}"; do
    if [ "${LAYERS[$i]}" = "$1" ]; then echo "$i"; return; fi
  done
  echo -1
}

check_tree() {
  local root=$1 bad=0 file layer inc target r_file r_target
  while IFS= read -r -d '' file; do
    layer=${file#"$root"/src/}
    layer=${layer%%/*}
    r_file=$(rank_of "$layer")
    if [ "$r_file" -lt 0 ]; then
      echo "check-layers: $file is in no known layer ($layer)"; bad=1; continue
    fi
    while IFS= read -r inc; do
      target=${inc%%/*}
      r_target=$(rank_of "$target")
      [ "$r_target" -lt 0 ] && continue  # a third-party or system header
      if [ "$r_target" -gt "$r_file" ]; then
        echo "check-layers: ${file#"$root"/} ($layer) includes \"$inc\" from the higher layer $target"
        bad=1
      fi
    done < <(sed -n -E 's/^[[:space:]]*#[[:space:]]*include[[:space:]]+"([^"]+)".*/\1/p' "$file")
  done < <(find "$root/src" -type f \( -name '*.h' -o -name '*.cpp' \) -print0)
  return $bad
}

if [ "${1:-}" = "--self-test" ]; then
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  mkdir -p "$tmp/src/world" "$tmp/src/train"
  printf '#include "train/driver.h"\n' > "$tmp/src/world/up.h"
  printf '#include "world/up.h"\n#include <vector>\n' > "$tmp/src/train/down.h"
  if out=$(check_tree "$tmp"); then
    echo "self-test FAILED: an upward include was not reported"; exit 1
  fi
  case "$out" in
    *"src/world/up.h (world) includes \"train/driver.h\""*) ;;
    *) echo "self-test FAILED: unexpected report: $out"; exit 1 ;;
  esac
  [ "$(printf '%s\n' "$out" | wc -l)" -eq 1 ] || { echo "self-test FAILED: the downward include was reported: $out"; exit 1; }
  echo "check-layers: self-test ok"
  exit 0
fi

root=$(cd "${1:-$(dirname "$0")/..}" && pwd)
if check_tree "$root"; then
  echo "check-layers: include direction ok"
else
  exit 1
fi
