#!/usr/bin/env bash
# Instruction counts of the step (Model2D::step, inclusive) of two
# rubble_reference2d binaries on reference problems (a), (b) and (c), under
# valgrind's callgrind: the repeatable figure of a speed comparison on a
# noisy machine (the counts do not depend on the load; wall times do).
#
#   apps/bench/callgrind_compare.sh OLD_BINARY NEW_BINARY [STEPS]
#
# Prints per problem the two counts and new / old.
set -euo pipefail
old=$1
new=$2
steps=${3:-300}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
count() { # binary problem args...
  local bin=$1 name=$2
  shift 2
  valgrind --tool=callgrind --callgrind-out-file="$out/$name.cg" "$bin" "$@" --steps "$steps" \
    >"$out/$name.log" 2>&1
  callgrind_annotate --inclusive=yes "$out/$name.cg" | grep -m1 'Model2D::step(double)' |
    awk '{gsub(",", "", $1); print $1}'
}
printf "%-28s %16s %16s %8s\n" problem old new new/old
for p in "a --cells 2000" "b --side 6" "c --cells 2000"; do
  set -- $p
  # (A binary without the problem prints n/a.)
  o=$(count "$old" old "$@" || true)
  n=$(count "$new" new "$@" || true)
  r=n/a
  [[ -n "$o" && -n "$n" ]] && r=$(printf "%.4f" "$(echo "$n / $o" | bc -l)")
  printf "%-28s %16s %16s %8s\n" "$p" "${o:-n/a}" "${n:-n/a}" "$r"
done
