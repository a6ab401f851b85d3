#!/usr/bin/env bash
# `mice cmdp train` end to end (bad input exits 2 and writes nothing, the same seed gives
# the same output, JSON arrays, the picture), and --plot of converge and underestimation.
# Usage: train_cli_test.sh MICE.
set -u
mice=$1
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "${here%/tests/*}/tests/expect.sh"  # $work (removed at exit), failures=0, expect, finish

"$mice" cmdp generate gridworld -o "$work/g.json" > /dev/null || exit 1
"$mice" cmdp generate garnet -S 12 -A 3 -b 3 --seed 1 -o "$work/n.json" > /dev/null || exit 1

# Bad input: exit 2, one message naming the option, no picture.
expect 2 "--algo: unknown value 'ppo'" "$mice" cmdp train --algo ppo "$work/g.json" --plot "$work/x.png"
expect 2 "--threshold: must be finite and >= 0" "$mice" cmdp train --algo cpo "$work/g.json" --threshold -1
expect 2 "--threshold: must be finite and >= 0" "$mice" cmdp train --algo cpo "$work/g.json" --threshold nan
expect 2 "--iterations: must be in \[1, 100000000\], got 0" "$mice" cmdp train --algo pidlag "$work/g.json" --iterations 0
expect 2 "--episodes: must be in \[1, 100000000\], got 0" "$mice" cmdp train --algo pidlag "$work/g.json" --episodes 0
expect 2 "--floor: must be in \[0, 1\), got 1" "$mice" cmdp train --algo cpo "$work/g.json" --floor 1
expect 2 "--kp: must be >= 0, got -1" "$mice" cmdp train --algo pidlag "$work/g.json" --kp -1
expect 2 "--solver: magic not in" "$mice" cmdp train --algo cpo "$work/g.json" --solver magic
expect 2 "cost" "$mice" cmdp train --algo mice-cpo "$work/g.json" --cost h=-1
no_file "$work/x.png"

# Same seed, same output; another seed, another output.
a=$("$mice" cmdp train --algo mice-cpo "$work/g.json" --iterations 10 --seed 3 --json)
b=$("$mice" cmdp train --algo mice-cpo "$work/g.json" --iterations 10 --seed 3 --json)
c=$("$mice" cmdp train --algo mice-cpo "$work/g.json" --iterations 10 --seed 4 --json)
if [ "$a" != "$b" ]; then echo "FAIL: same seed, different output"; failures=$((failures + 1)); fi
if [ "$a" = "$c" ]; then echo "FAIL: different seeds, same output"; failures=$((failures + 1)); fi
expect 0 '"violations_cumulative"' "$mice" cmdp train --algo pidlag "$work/g.json" --iterations 5 --json
expect 0 '"runs"' "$mice" cmdp train --algo all "$work/g.json" --iterations 5 --json
expect 0 "violations" "$mice" cmdp train --algo cpo "$work/g.json" --iterations 5 --threshold 0.5

# Pictures (skipped without gnuplot).
if command -v gnuplot > /dev/null; then
  expect 0 "plot" "$mice" cmdp train --algo all "$work/g.json" --iterations 5 --plot "$work/t.png"
  expect 0 "plot" "$mice" cmdp converge "$work/n.json" --updates 2000000 --plot "$work/c.png"
  expect 0 "plot" "$mice" cmdp underestimation "$work/n.json" --seeds 3 --updates 20000 --plot "$work/u.png"
  for f in t c u; do
    if [ "$(head -c 8 "$work/$f.png" | od -An -tx1 | tr -d ' \n')" != 89504e470d0a1a0a ]; then
      echo "FAIL: $f.png is not a PNG"; failures=$((failures + 1))
    fi
  done
fi
# --check-bounds: every update of CPO and MICE-CPO against its exact bounds (none that
# must hold is exceeded), in the JSON, the text tables and a second picture.
"$mice" cmdp generate gridworld --threshold 3 -o "$work/g3.json" >/dev/null
expect 0 '"bounds_exceeded": 0' "$mice" cmdp train --algo mice-cpo "$work/g3.json" --iterations 6 --check-bounds --json
check '[ "$("$mice" cmdp train --algo cpo "$work/g3.json" --iterations 6 --check-bounds --json | grep -c '"cpo_tv"')" -eq 6 ]' "six updates, each with its bounds"
expect 0 "proof_supported" "$mice" cmdp train --algo cpo "$work/g3.json" --iterations 4 --check-bounds
expect 0 "bounds exceeded" "$mice" cmdp train --algo all "$work/g3.json" --iterations 3 --check-bounds
if command -v gnuplot >/dev/null; then
  expect 0 "bounds_plot" "$mice" cmdp train --algo mice-cpo "$work/g3.json" --iterations 4 --check-bounds --plot "$work/tb.png"
  check '[ -s "$work/tb-bounds.png" ]' "the bounds picture"
fi

finish
