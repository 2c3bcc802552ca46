#!/bin/sh
# Seconds (user) and peak memory of compiling one file that calls plan(), at -O2, in the same run:
#   header-only: the whole planner compiled into the file;
#   icub_planner: the file with TRIGRASP_EXTERN_ICUB_PLANNER (what trigrasp::icub_planner
#                 defines), and once, the instantiation file the target adds to a project.
#   benchmarks/compile_time.sh [include_dir] [more include_dir...]
# With more than one include folder (e.g. an older checkout's), the header-only figure of each
# is printed too, for a before-and-after comparison. Needs GNU time (/usr/bin/time).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
includes=${*:-$here/../include}
out=$(mktemp -d)
measure() {  # label, then the compiler's arguments
  label=$1
  shift
  /usr/bin/time -f "%U %M" -o "$out/time" g++ -std=c++20 -O2 -isystem /usr/include/eigen3 "$@" -o "$out/x.o"
  read -r seconds kilobytes <"$out/time"
  printf '| %s | %s s | %s MB |\n' "$label" "$seconds" "$((kilobytes / 1024))"
}
echo "| what | compile (user) | peak memory |"
echo "|---|---|---|"
for inc in $includes; do
  measure "header-only, $inc" -I"$inc" -c "$here/compile_time_consumer.cpp"
done
inc=$(echo "$includes" | cut -d' ' -f1)
if [ -f "$inc/trigrasp/planner/icub_planner.cpp" ]; then
  measure "with trigrasp::icub_planner: the file" -I"$inc" -DTRIGRASP_EXTERN_ICUB_PLANNER -c "$here/compile_time_consumer.cpp"
  measure "with trigrasp::icub_planner: icub_planner.cpp, once" -I"$inc" -DTRIGRASP_EXTERN_ICUB_PLANNER -c "$inc/trigrasp/planner/icub_planner.cpp"
fi
rm -rf "$out"
