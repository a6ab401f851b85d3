#!/usr/bin/env bash
# cli_test.sh CASE MICE: one end-to-end case of the mice command line.
set -u
case_name=$1
mice=$2

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "${here%/tests/*}/tests/expect.sh"  # $work (removed at exit), failures=0, expect, finish

case "$case_name" in
  demo)
    "$mice" demo --out "$work/demo" >"$work/demo.log" 2>&1
    rc=$?
    check '[ "$rc" -eq 0 ] && grep -q "constrained optimum" "$work/demo.log"' "demo exits 0"
    # The text grid prints the top row first, with S at the start (0,0) on the last line.
    check 'grep -A5 "^constrained optimal policy" "$work/demo.log" | tail -1 | grep -qE "^ +S "' \
      "the text grid ends with the bottom row, S first"
    if command -v gnuplot >/dev/null; then
      # The pictures come from the recipes (named beside each) with their data beside them.
      check 'grep -qE "value_cost.png +\(plots/heatmap.gp\)" "$work/demo.log"' "heatmap recipe named"
      check 'grep -qE "training.png +\(plots/curves.gp\)" "$work/demo.log"' "curves recipe named"
      check 'grep -qE "underestimation.png +\(plots/bars.gp\)" "$work/demo.log"' "bars recipe named"
      for f in value_cost cost intrinsic actions training training_rescaled convergence underestimation; do
        check '[ -s "$work/demo/$f.png" ] && [ -s "$work/demo/$f.csv" ]' "$f.png and $f.csv"
      done
      check '[ "$(grep -c ",\"hazard\"$" "$work/demo/cost.csv")" -eq 6 ]' "6 hazard cells marked"
    fi
    ;;
  generate_solve_optimum)
    expect 0 "wrote gridworld" "$mice" cmdp generate gridworld -o "$work/g.json"
    expect 0 '"J_R"' "$mice" cmdp solve "$work/g.json" --json
    expect 0 "solver +lu" "$mice" cmdp solve "$work/g.json" --solver lu
    expect 0 "solver +krylov" "$mice" cmdp solve "$work/g.json" --solver krylov
    expect 0 "lambda" "$mice" cmdp optimum "$work/g.json" --policy-out "$work/pi.json"
    expect 0 "policy +$work/pi.json" "$mice" cmdp solve "$work/g.json" --policy "$work/pi.json"
    expect 0 "wrote garnet" "$mice" cmdp generate garnet -S 30 -A 3 --seed 4 -o "$work/r.json"
    expect 0 "feasible +true" "$mice" cmdp optimum "$work/r.json"
    expect 0 "wrote chain" "$mice" cmdp generate chain -n 8 -o "$work/c.json"
    expect 0 "wrote chain" "$mice" cmdp generate chain -n 8 --threshold -1 -o "$work/c2.json"
    expect 0 "infeasible" "$mice" cmdp optimum "$work/c2.json"
    expect 0 '"states": 400' "$mice" bench cmdp-eval --grid 20 --json
    ;;
  bad_inputs)
    "$mice" cmdp generate chain -n 4 -o "$work/ok.json" >/dev/null
    # A transition row that does not sum to 1.
    sed 's/\[0,0,0,0.9\]/[0,0,0,0.5]/' "$work/ok.json" >"$work/rowsum.json"
    expect 2 "transitions \(s=0, a=0\).*sum" "$mice" cmdp solve "$work/rowsum.json"
    # Numbers in messages carry the digits that show the problem (not "1.000000").
    sed 's/\[0,0,0,0.9\]/[0,0,0,0.9000001]/' "$work/ok.json" >"$work/rowsum2.json"
    expect 2 "sum to 1.0000001, expected 1" "$mice" cmdp solve "$work/rowsum2.json"
    sed 's/"gamma":0.95/"gamma":1.0000001/' "$work/ok.json" >"$work/gamma2.json"
    expect 2 "gamma: must be in \[0, 1\), got 1.0000001" "$mice" cmdp solve "$work/gamma2.json"
    # A negative probability.
    sed 's/\[0,0,0,0.9\]/[0,0,0,-0.9]/' "$work/ok.json" >"$work/neg.json"
    expect 2 "transitions\[0\]\[3\].*negative" "$mice" cmdp solve "$work/neg.json"
    # gamma outside [0, 1).
    sed 's/"gamma":0.95/"gamma":1.0/' "$work/ok.json" >"$work/gamma.json"
    expect 2 "gamma.*\[0, 1\)" "$mice" cmdp solve "$work/gamma.json"
    # Mismatched sizes.
    sed 's/"states":4/"states":5/' "$work/ok.json" >"$work/size.json"
    expect 2 "expected 5" "$mice" cmdp solve "$work/size.json"
    # A truncated file.
    head -c 200 "$work/ok.json" >"$work/trunc.json"
    expect 2 "trunc.json:1:[0-9]+: invalid JSON" "$mice" cmdp solve "$work/trunc.json"
    # A missing file.
    expect 2 "cannot open" "$mice" cmdp solve "$work/none.json"
    # Bad generator options write nothing.
    expect 2 "slip" "$mice" cmdp generate gridworld --slip 2 -o "$work/bad1.json"
    no_file "$work/bad1.json"
    expect 2 "gamma" "$mice" cmdp generate garnet --gamma 1 -o "$work/bad2.json"
    no_file "$work/bad2.json"
    expect 2 "threshold.*finite" "$mice" cmdp generate chain --threshold nan -o "$work/bad3.json"
    no_file "$work/bad3.json"
    expect 2 "hazard" "$mice" cmdp generate gridworld --hazard 99,1 -o "$work/bad4.json"
    no_file "$work/bad4.json"
    # A bad policy file, and an unknown solver.
    echo '{"format":"mice-policy","version":1,"states":4,"actions":2,"probabilities":[[1,0],[0.5,0.6],[1,0],[0,1]]}' >"$work/p.json"
    expect 2 "probabilities\[1\].*sum" "$mice" cmdp solve "$work/ok.json" --policy "$work/p.json"
    expect 2 "--solver: magic not in {auto,lu,krylov}" "$mice" cmdp solve "$work/ok.json" --solver magic
    # Unknown tasks and versions, and cost keys that belong to the learner's own flags.
    expect 2 "unknown task 'Foo-v0'" "$mice" bench env --task Foo-v0 --steps 10
    expect 2 "unknown version 'v3'" "$mice" bench env --task SafetyHopperVelocity-v3 --steps 10
    expect 2 "own flag --h" "$mice" cmdp qlearn "$work/ok.json" --intrinsic memory --cost h=2
    expect 2 "key capacity: must be in \[1, 1000000\], got 0" "$mice" cmdp qlearn "$work/ok.json" --intrinsic memory --cost capacity=0
    # CLI11's own errors: one line with the prefix; an empty --env / --out is refused; a
    # directory given as a model file and an output that is a symbolic link are named.
    expect 2 "^mice: error: The following argument was not expected: --bogus \(see --help\)$" "$mice" train --bogus
    expect 2 "^mice: error: --env: must not be empty" "$mice" train --algo cpo --env "" --out "$work/e1"
    expect 2 "^mice: error: --out: must not be empty" "$mice" train --algo cpo --out ""
    no_file "$work/e1"
    mkdir -p "$work/adir"
    expect 2 "adir: is a directory, not a file" "$mice" cmdp solve "$work/adir"
    echo keep >"$work/linked.txt"
    ln -s "$work/linked.txt" "$work/link.json"
    expect 2 "link.json: is a symbolic link" "$mice" cmdp generate garnet -S 3 -A 2 -b 2 -o "$work/link.json"
    check '[ -L "$work/link.json" ] && [ "$(cat "$work/linked.txt")" = keep ]' "the link and its target left as they were"
    # Sizes and integers: refused before anything is allocated, never clamped.
    expect 2 "--states: must be in \[1, 134217728\], got 100000000000" "$mice" cmdp generate garnet -S 1e11 -o "$work/big1.json"
    expect 2 "--seed: 99999999999999999999 is out of range" "$mice" cmdp generate garnet --seed 99999999999999999999 -o "$work/big2.json"
    expect 2 "exceeds the limit of 134217728 state-action pairs" "$mice" cmdp generate garnet -S 100000000 -A 1000 -b 1 -o "$work/big3.json"
    expect 2 "exceeds the limit of 1073741824 transitions" "$mice" cmdp generate garnet -S 100000 -A 100 -b 100000 -o "$work/big4.json"
    expect 2 "--width: must be in \[1, 134217728\], got 0" "$mice" cmdp generate gridworld --width 0 -o "$work/big5.json"
    no_file "$work/big1.json"; no_file "$work/big2.json"; no_file "$work/big3.json"; no_file "$work/big4.json"
    sed 's/"actions": *[0-9]*/"actions":1000000000000/' "$work/ok.json" >"$work/huge.json"
    expect 2 "actions: .*exceeds the limit" "$mice" cmdp solve "$work/huge.json"
    expect 2 "--instances: 1e20 is out of range" "$mice" prove --instances 1e20
    expect 2 "--instances: '2.5' is not an integer" "$mice" prove --instances 2.5
    expect 2 "--steps: 1e20 is out of range" "$mice" bench env --steps 1e20
    expect 2 "--batch: 0 is out of range" "$mice" bench mlp --batch 0
    expect 2 "--grid: 99999999999 is out of range" "$mice" bench cmdp-eval --grid 99999999999
    expect 2 "--updates: '2.5' is not an integer" "$mice" cmdp qlearn "$work/ok.json" --updates 2.5
    expect 2 "--seed: 18446744073709551616 is out of range" "$mice" cmdp qlearn "$work/ok.json" --seed 18446744073709551616
    # A failed optimum run leaves an existing policy file untouched.
    echo keep >"$work/keep.json"
    expect 2 "cannot open" "$mice" cmdp optimum "$work/none.json" --policy-out "$work/keep.json"
    grep -q keep "$work/keep.json" || { echo "FAIL: keep.json overwritten"; failures=$((failures + 1)); }
    ;;
  nav)
    # The navigation tasks: a layout picture, the bench, bad task names (exit 2).
    if command -v gnuplot >/dev/null; then
      expect 0 "png +$work/layout.png" "$mice" env render SafetyPointGoal1-v0 --seed 3 -o "$work/layout.png"
      check "[ \"\$(head -c 4 '$work/layout.png' | tail -c 3)\" = PNG ]" "layout.png is a PNG"
      expect 0 "png" "$mice" env render SafetyCarCircle1-v0 --seed 1 -o "$work/circle.png"
    fi
    expect 2 "unknown level 2 of SafetyPointGoal" "$mice" env render SafetyPointGoal2-v0 -o "$work/bad.png"
    no_file "$work/bad.png"
    expect 2 "not a navigation task" "$mice" env render SafetyHopperVelocity-v1 -o "$work/bad.png"
    no_file "$work/bad.png"
    expect 2 "unknown version 'v1' of SafetyCarGoal1" "$mice" bench env --task SafetyCarGoal1-v1
    expect 0 '"task": "SafetyCarCircle1-v0"' "$mice" bench env --task SafetyCarCircle1-v0 --steps 2000 --json
    # Training on a navigation task is the same for 1 and 2 threads (Time/* aside).
    for t in 1 2; do
      expect 0 "EpRet" "$mice" train --algo pidlag --env SafetyPointCircle1-v0 --steps 2000 --seed 4 \
        --out "$work/run$t" steps_per_epoch=1000 num_envs=2 threads=$t update_iters=2
    done
    check "cmp -s <(strip_time '$work/run1/progress.csv') <(strip_time '$work/run2/progress.csv')" \
      "PointCircle1 training identical on 1 and 2 threads"
    ;;
  usage)
    expect 0 "Usage" "$mice" --help
    expect 0 "solve" "$mice" cmdp --help
    expect 2 "" "$mice" no-such-command
    expect 2 "" "$mice" cmdp solve
    expect 2 "" "$mice" cmdp generate garnet --states abc -o "$work/x.json"
    ;;
  *)
    echo "unknown case $case_name"; exit 2
    ;;
esac

finish
