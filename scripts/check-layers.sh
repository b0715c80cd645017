#!/usr/bin/env bash
# Checks the layer order of src/ (cmake/layers.txt, lowest first; CMake reads the same list):
# every #include "layer/..." under src/ points to the file's own layer or one below it, and, given
# the link graph CMake writes at configure time (build/hrssm-layer-links.txt: "<layer>: <linked
# layer>..." per hrssm_<layer> library), every library links only hrssm_ libraries of lower layers.
# Usage: check-layers.sh [REPO_ROOT] [--links FILE] -> "include direction ok" (and "link direction
#                                                       ok"), or one line per violation, exit 1
#        check-layers.sh --self-test                -> an upward include in a scratch tree is caught
#        check-layers.sh --self-test-links [CMAKE]  -> an upward target_link_libraries in a scratch
#                                                       CMake project is written out and caught
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
LAYER_LIST=$here/cmake/layers.txt
mapfile -t LAYERS < <(grep -v -e '^#' -e '^[[:space:]]*$' "$LAYER_LIST")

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
      echo "check-layers: $file is in no layer of cmake/layers.txt ($layer)"; bad=1; continue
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

# Each line of the graph: "<layer>: <linked layer> ..." (only hrssm_ libraries that are layers).
check_links() {
  local graph=$1 bad=0 layer linked r_layer target
  [ -s "$graph" ] || { echo "check-layers: no link graph in $graph (written when CMake configures)"; return 1; }
  while IFS=: read -r layer linked; do
    r_layer=$(rank_of "$layer")
    if [ "$r_layer" -lt 0 ]; then
      echo "check-layers: the library hrssm_$layer is no layer of cmake/layers.txt"; bad=1; continue
    fi
    for target in $linked; do
      if [ "$(rank_of "$target")" -gt "$r_layer" ]; then
        echo "check-layers: hrssm_$layer ($layer) links hrssm_$target from the higher layer $target"
        bad=1
      fi
    done
  done < "$graph"
  return $bad
}

# The scratch folder of a self-test (global: the EXIT trap runs after the function returned).
tmp=
scratch_folder() {
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
}

self_test_includes() {
  local out
  scratch_folder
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
}

# A scratch project of three layer libraries through cmake/HrssmLayers.cmake's graph writer: world
# links train (up, through a generator expression), train links world and a non-layer helper.
self_test_links() {
  local cmake=${1:-cmake} out
  scratch_folder
  cat > "$tmp/CMakeLists.txt" <<EOF
cmake_minimum_required(VERSION 3.18)
project(layer_links_self_test LANGUAGES NONE)
include("$here/cmake/HrssmLayers.cmake")
foreach(lib hrssm_common hrssm_world hrssm_train hrssm_helper)
  add_library(\${lib} INTERFACE)
endforeach()
target_link_libraries(hrssm_world INTERFACE hrssm_common \$<BUILD_INTERFACE:hrssm_train>)
target_link_libraries(hrssm_train INTERFACE hrssm_world hrssm_helper)
hrssm_write_layer_links("\${PROJECT_BINARY_DIR}/links.txt")
EOF
  "$cmake" -S "$tmp" -B "$tmp/build" > "$tmp/configure.log" 2>&1 ||
    { echo "self-test FAILED: the scratch project did not configure:"; cat "$tmp/configure.log"; exit 1; }
  if out=$(check_links "$tmp/build/links.txt"); then
    echo "self-test FAILED: an upward link was not reported ($(tr '\n' ';' < "$tmp/build/links.txt"))"; exit 1
  fi
  [ "$out" = "check-layers: hrssm_world (world) links hrssm_train from the higher layer train" ] ||
    { echo "self-test FAILED: unexpected report: $out"; exit 1; }
  echo "check-layers: link self-test ok"
}

case "${1:-}" in
  --self-test) self_test_includes; exit 0 ;;
  --self-test-links) self_test_links "${2:-}"; exit 0 ;;
esac

root=$here
links=
while [ $# -gt 0 ]; do
  case "$1" in
    --links) links=${2:?--links needs a file}; shift 2 ;;
    *) root=$(cd "$1" && pwd); shift ;;
  esac
done
status=0
if check_tree "$root"; then echo "check-layers: include direction ok"; else status=1; fi
if [ -n "$links" ]; then
  if check_links "$links"; then echo "check-layers: link direction ok"; else status=1; fi
fi
exit $status
