#!/bin/sh
# Plans on every view of a data folder with the defaults and with --no-fallbacks, budgets long enough
# that no deadline is hit, and writes one JSON per view and setting without its timings, so that
# two builds can be compared with `diff -r`: a change meant to keep the behaviour must leave
# every file as it was.
#   benchmarks/plan_every_view.sh build/examples/trigrasp-plan ../shared/data/views /tmp/plans-after
#   diff -r /tmp/plans-before /tmp/plans-after && echo same
# Needs jq (Debian: jq).
set -eu
cli=$1 views=$2 out=$3
mkdir -p "$out"
for cloud in "$views"/*.pcd; do
  name=$(basename "$cloud" .pcd)
  for setting in defaults no-fallbacks; do
    flag=""
    [ "$setting" = no-fallbacks ] && flag="--no-fallbacks"
    # shellcheck disable=SC2086
    "$cli" "$cloud" $flag --budget 120 --threads 2 --json - |
      jq 'del(.seconds)' >"$out/$name.$setting.json"
    if [ "$(jq .deadline_hit "$out/$name.$setting.json")" != false ]; then
      echo "$name ($setting): the deadline was hit, so the comparison would depend on timing" >&2
      exit 1
    fi
  done
done
echo "$(ls "$out" | wc -l) plans in $out"
