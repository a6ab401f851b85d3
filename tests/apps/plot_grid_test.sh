#!/usr/bin/env bash
# `mice cmdp plot-grid` end to end: four PNGs and their CSVs for a gridworld, exit 2 for a
# Garnet model.
# Usage: plot_grid_test.sh MICE. Exits 77 (skipped) when gnuplot is not installed.
set -u
mice="$1"
if ! command -v gnuplot > /dev/null; then
  echo "gnuplot is not installed: test skipped"
  exit 77
fi
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# A gridworld gives four real PNGs (8-byte signature, more than 2 kB).
"$mice" cmdp generate gridworld -o "$dir/g.json" > /dev/null || fail "generate gridworld"
"$mice" cmdp plot-grid "$dir/g.json" --policy optimum -o "$dir/out" > "$dir/log" ||
  fail "plot-grid exited $?: $(cat "$dir/log")"
for f in value_cost cost actions intrinsic; do
  png="$dir/out/$f.png"
  [ "$(head -c 8 "$png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "$f.png is not a PNG"
  [ "$(stat -c %s "$png")" -gt 2000 ] || fail "$f.png is too small"
done
[ "$(ls "$dir/out" | wc -l)" -eq 8 ] || fail "unexpected files in the output folder: $(ls "$dir/out")"

# Each picture's data beside it: one row x,y,value,label,marks per cell of the 7 x 5 grid,
# the six hazard cells, the start (0,0) and the goal (6,0) marked (plots/heatmap.gp).
csv="$dir/out/actions.csv"
[ "$(grep -vc '^#' "$csv")" -eq 35 ] || fail "actions.csv has $(grep -vc '^#' "$csv") rows, expected 35"
[ "$(grep -c ',"hazard"$' "$csv")" -eq 6 ] || fail "actions.csv does not mark the 6 hazard cells"
grep -q '^0,0,.*,"start"$' "$csv" || fail "actions.csv does not mark the start (0,0)"
grep -q '^6,0,.*,"goal"$' "$csv" || fail "actions.csv does not mark the goal (6,0)"

# A model without a grid is rejected with exit status 2 and a clear message.
"$mice" cmdp generate garnet -o "$dir/garnet.json" > /dev/null || fail "generate garnet"
"$mice" cmdp plot-grid "$dir/garnet.json" -o "$dir/out2" 2> "$dir/err"
status=$?
[ "$status" -eq 2 ] || fail "garnet model: exit status $status, expected 2"
grep -q "not a gridworld model" "$dir/err" || fail "garnet model: message was $(cat "$dir/err")"
[ ! -e "$dir/out2" ] || fail "garnet model: output folder was created"
echo "ok"
