#!/usr/bin/env bash
# sweep_cli.sh MICE: `mice sweep` runs every run of a grid, redoes nothing that had
# finished, resumes what a killed sweep left, splits runs over ranks, and refuses bad
# grids (exit 2, nothing written).
set -u
mice=$1
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "${here%/tests/*}/tests/expect.sh"  # $work (removed at exit), failures=0, expect, finish

# grid OUT STEPS: 2 algorithms x 2 seeds of Hopper, epochs of 400 steps.
grid() {
  cat <<JSON
{"out": "$1", "algos": ["cpo", "pidlag"], "tasks": ["SafetyHopperVelocity-v1"],
 "seeds": [1, 2], "steps": $2, "common": {"steps_per_epoch": 400, "update_iters": 2}}
JSON
}
epoch_of() { grep -o '"epoch":[0-9]*' "$1/checkpoints/latest.json" | head -1 | cut -d: -f2; }
names="cpo_SafetyHopperVelocity-v1_s1 cpo_SafetyHopperVelocity-v1_s2 pidlag_SafetyHopperVelocity-v1_s1 pidlag_SafetyHopperVelocity-v1_s2"

# Two runs at a time: four complete run directories.
grid "$work/a" 800 >"$work/a.json"
expect 0 "4 runs, 0 failed" "$mice" sweep "$work/a.json" --jobs 2
for n in $names; do check '[ "$(epoch_of "$work/a/$n")" = 2 ]' "$n finished (2 epochs)"; done
check '[ -s "$work/a/logs/cpo_SafetyHopperVelocity-v1_s1.log" ] && [ -s "$work/a/sweep_rank0.json" ]' "logs and record"

# Again: nothing is redone.
cp "$work/a/cpo_SafetyHopperVelocity-v1_s1/progress.csv" "$work/a.progress"
expect 0 "4 of 4 runs of rank 0 already finished" "$mice" sweep "$work/a.json"
check 'cmp -s "$work/a.progress" "$work/a/cpo_SafetyHopperVelocity-v1_s1/progress.csv"' "finished run untouched"

# Killed midway (SIGKILL, children die with it) and restarted: what had finished is not
# redone, the rest is resumed, and every run equals the same run of an unbroken sweep.
grid "$work/b" 8000 >"$work/b.json"
grid "$work/c" 8000 >"$work/c.json"
"$mice" sweep "$work/b.json" --jobs 1 >/dev/null 2>&1 &
pid=$!
for _ in $(seq 600); do
  [ -s "$work/b/sweep_rank0.json" ] && [ -e "$work/b/cpo_SafetyHopperVelocity-v1_s2/checkpoints/latest.json" ] && break
  sleep 0.1
done
kill -9 "$pid"
wait "$pid" 2>/dev/null
sleep 0.5
first="$work/b/cpo_SafetyHopperVelocity-v1_s1"
check '[ "$(epoch_of "$first")" = 20 ]' "first run finished before the kill"
second_epoch=$(epoch_of "$work/b/cpo_SafetyHopperVelocity-v1_s2")
check '[ "$second_epoch" -lt 20 ]' "second run stopped midway (epoch $second_epoch)"
cp "$first/progress.csv" "$work/b.progress"
expect 0 "1 of 4 runs of rank 0 already finished" "$mice" sweep "$work/b.json" --jobs 2
check 'cmp -s "$work/b.progress" "$first/progress.csv"' "finished run not redone"
expect 0 "4 runs, 0 failed" "$mice" sweep "$work/c.json" --jobs 2
for n in $names; do
  strip_time "$work/b/$n/progress.csv" >"$work/b.csv"
  strip_time "$work/c/$n/progress.csv" >"$work/c.csv"
  check 'cmp -s "$work/b.csv" "$work/c.csv"' "$n after kill and restart equals the unbroken run"
done

# Ranks (as mpirun sets them): each of two ranks takes every second run.
grid "$work/d" 400 >"$work/d.json"
OMPI_COMM_WORLD_RANK=0 OMPI_COMM_WORLD_SIZE=2 "$mice" sweep "$work/d.json" >"$work/d0.out" 2>&1 &
OMPI_COMM_WORLD_RANK=1 OMPI_COMM_WORLD_SIZE=2 "$mice" sweep "$work/d.json" >"$work/d1.out" 2>&1
wait
check 'grep -q "rank 0 of 2: 2 runs, 0 failed" "$work/d0.out" && grep -q "rank 1 of 2: 2 runs, 0 failed" "$work/d1.out"' "two ranks, two runs each"
for n in $names; do check '[ "$(epoch_of "$work/d/$n")" = 1 ]' "$n finished by its rank"; done

# A run whose start was killed while its config.json was being written (only the lock and
# the temporary file left): the sweep lists it as new and runs it.
grid "$work/e" 400 >"$work/e.json"
mkdir -p "$work/e/cpo_SafetyHopperVelocity-v1_s1"
touch "$work/e/cpo_SafetyHopperVelocity-v1_s1/.lock" "$work/e/cpo_SafetyHopperVelocity-v1_s1/.config.json.tmp.31"
expect 0 "cpo_SafetyHopperVelocity-v1_s1 +new" "$mice" sweep "$work/e.json" --dry-run
expect 0 "4 runs, 0 failed" "$mice" sweep "$work/e.json" --jobs 2

# Bad grids: exit 2, one message naming the field, nothing written.
echo '{"out": "'"$work"'/x", "algos": ["cpo"],' >"$work/bad1.json"
expect 2 "bad1.json" "$mice" sweep "$work/bad1.json"
echo '{"out": "'"$work"'/x", "algos": ["ppo"], "tasks": ["SafetyHopperVelocity-v1"], "seeds": [0]}' >"$work/bad2.json"
expect 2 "algos\[0\].*unknown algorithm 'ppo'" "$mice" sweep "$work/bad2.json"
echo '{"out": "'"$work"'/x", "algos": ["cpo"], "tasks": ["SafetyHopperVelocity-v1"], "seeds": [-1]}' >"$work/bad3.json"
expect 2 "seeds\[0\].*integer >= 0" "$mice" sweep "$work/bad3.json"
echo '{"out": "'"$work"'/x", "algos": ["cpo"], "tasks": ["Nope-v1"], "seeds": [0]}' >"$work/bad4.json"
expect 2 "Nope-v1" "$mice" sweep "$work/bad4.json"
echo '{"out": "'"$work"'/x", "algos": ["cpo"], "tasks": ["SafetyHopperVelocity-v1"], "seeds": [0], "colour": 1}' >"$work/bad5.json"
expect 2 "colour.*unknown field" "$mice" sweep "$work/bad5.json"
echo '{"out": "'"$work"'/x", "algos": ["cpo"], "tasks": ["SafetyHopperVelocity-v1"], "seeds": [0], "keys": {"gamma": [0.99, 2]}}' >"$work/bad6.json"
expect 2 "gamma" "$mice" sweep "$work/bad6.json"
echo '{"out": "'"$work"'/x", "algos": [], "tasks": ["SafetyHopperVelocity-v1"], "seeds": [0]}' >"$work/bad7.json"
expect 2 "algos.*non-empty" "$mice" sweep "$work/bad7.json"
# 400 seeds x 300 values = 120,000 runs, over the limit of 100,000: refused before any
# run is built.
seeds=$(seq -s, 0 399)
values=$(seq -s, 1 300)
echo '{"out": "'"$work"'/x", "algos": ["cpo"], "tasks": ["SafetyHopperVelocity-v1"], "seeds": ['"$seeds"'], "keys": {"cost_limit": ['"$values"']}}' >"$work/bad8.json"
expect 2 "400 x 300 runs, more than the limit of 100000" "$mice" sweep "$work/bad8.json"
no_file "$work/x"
# Key lists and common entries that contradict an axis, a key list overriding a common
# entry, and one configuration spelled twice ([25, 25.0]): refused, nothing written.
h='"out": "'"$work"'/x", "algos": ["cpo"], "tasks": ["SafetyHopperVelocity-v1"], "seeds": [0]'
echo "{$h, \"keys\": {\"env\": [\"SafetyWalker2dVelocity-v1\"]}}" >"$work/c1.json"
expect 2 "keys.env: is an axis of the grid" "$mice" sweep "$work/c1.json"
echo "{$h, \"keys\": {\"seed\": [1, 2]}}" >"$work/c2.json"
expect 2 "keys.seed: is an axis of the grid" "$mice" sweep "$work/c2.json"
echo "{$h, \"common\": {\"seed\": 4}}" >"$work/c3.json"
expect 2 "common.seed: is an axis of the grid; give it in 'seeds'" "$mice" sweep "$work/c3.json"
echo "{$h, \"steps\": 800, \"common\": {\"total_steps\": 400}}" >"$work/c4.json"
expect 2 "common.total_steps: contradicts the grid's 'steps'" "$mice" sweep "$work/c4.json"
echo "{$h, \"common\": {\"gamma\": 0.9}, \"keys\": {\"gamma\": [0.95]}}" >"$work/c5.json"
expect 2 "keys.gamma: is also in 'common'" "$mice" sweep "$work/c5.json"
echo "{$h, \"keys\": {\"cost_limit\": [25, 25.0]}}" >"$work/c6.json"
expect 2 "have the same configuration" "$mice" sweep "$work/c6.json" --dry-run
no_file "$work/x"
# One sweep per folder (and rank) at a time: a second one is refused while the first
# runs, and leaves the first one's record alone.
grid "$work/two" 2400 >"$work/two.json"
"$mice" sweep "$work/two.json" >/dev/null 2>&1 &
first=$!
for _ in $(seq 500); do [ -e "$work/two/.sweep_rank0.lock" ] && break; sleep 0.01; done
sleep 0.2
expect 2 "is being swept by another mice sweep as rank 0 \(pid $first\)" "$mice" sweep "$work/two.json"
wait "$first"
rc=$?
check '[ "$rc" -eq 0 ]' "the first sweep finished"
expect 0 "4 runs, 0 failed" "$mice" sweep "$work/two.json"
# A changed grid does not reuse or overwrite the runs of the old one.
grid "$work/a" 1200 >"$work/a2.json"
expect 2 "another configuration" "$mice" sweep "$work/a2.json"
check 'cmp -s "$work/a.progress" "$work/a/cpo_SafetyHopperVelocity-v1_s1/progress.csv"' "old run untouched"

finish
