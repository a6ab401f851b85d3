#!/usr/bin/env bash
# preset_cli.sh MICE: `mice train --preset`, presets in sweep grids, and reward / cost
# normalization end to end (a resumed run equals an unbroken one bit for bit).
set -u
mice=$1
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "${here%/tests/*}/tests/expect.sh"  # $work (removed at exit), failures=0, expect, finish

# The presets and what each sets, with its source.
expect 0 "mice-authors" "$mice" train --list-presets
expect 0 "num_envs +10 +ShiqingGao/MICE@12666e67 omnisafe/configs/on-policy/MICE.yaml:26" \
  "$mice" train --algo mice-cpo --preset mice-authors --list-keys
expect 0 "not for pidlag, skipped: mice.variant" "$mice" train --algo pidlag --preset mice-authors --list-keys
expect 2 "unknown preset 'nope' \(known: omnisafe-cpo" "$mice" train --algo cpo --preset nope --out "$work/x1"
no_file "$work/x1"
expect 2 "preset omnisafe-cppopid is for pidlag, mice-pidlag, not cpo" \
  "$mice" train --algo cpo --preset omnisafe-cppopid --out "$work/x2"
no_file "$work/x2"

# Normalization on (the mice-authors preset, 2 environments): deterministic, and a run
# stopped after one epoch and resumed equals the unbroken run bit for bit.
args=(--algo mice-cpo --preset mice-authors --env SafetyHopperVelocity-v1 --steps 1200 --seed 3
      num_envs=2 steps_per_epoch=400 update_iters=2 eval_episodes=1)
expect 0 "preset mice-authors" "$mice" train "${args[@]}" --out "$work/n-a"
check 'grep -q "\"preset\": \"mice-authors\"" "$work/n-a/config.json"' "config.json records the preset"
check 'grep -q "\"reward_normalize\": true" "$work/n-a/config.json"' "the preset's keys are in config.json"
check 'grep -q "\"num_envs\": 2" "$work/n-a/config.json"' "key=value after the preset overrides it"
check 'grep -q "reward_normalizer" "$work/n-a/checkpoints/latest.json"' "checkpoint holds the reward normalizer"
expect 0 "resume_with" "$mice" train "${args[@]}" --out "$work/n-r" --stop-after 1
expect 0 "epochs_done +3" "$mice" train --resume "$work/n-r"
strip_time "$work/n-a/progress.csv" >"$work/n-a.csv"
strip_time "$work/n-r/progress.csv" >"$work/n-r.csv"
same "$work/n-a.csv" "$work/n-r.csv"
same "$work/n-a/checkpoints/latest.json" "$work/n-r/checkpoints/latest.json"
cut -d, -f1-13 "$work/n-a/eval.csv" >"$work/n-a.eval"  # without the wall-clock column
cut -d, -f1-13 "$work/n-r/eval.csv" >"$work/n-r.eval"
same "$work/n-a.eval" "$work/n-r.eval"
# Without the normalization keys the run differs (they act).
expect 0 "epochs_done +3" "$mice" train "${args[@]}" --out "$work/n-off" reward_normalize=false cost_normalize=false
strip_time "$work/n-off/progress.csv" >"$work/n-off.csv"
if cmp -s "$work/n-a.csv" "$work/n-off.csv"; then echo "FAIL: normalization ignored"; failures=$((failures + 1)); fi
# A corrupt normalizer in the checkpoint: exit 2 naming the field, nothing overwritten.
cp -r "$work/n-r" "$work/n-c"
sed -i 's/"reward_normalizer":{/"reward_normalizer":{"count":-1,/' "$work/n-c/checkpoints/latest.json"
expect 2 "reward_normalizer" "$mice" train --resume "$work/n-c"

# A sweep grid with a preset: every run starts from it.
cat >"$work/grid.json" <<JSON
{"out": "$work/sw", "algos": ["cpo", "pidlag"], "tasks": ["SafetyHopperVelocity-v1"], "seeds": [0],
 "steps": 400, "preset": "mice-authors",
 "common": {"num_envs": 2, "steps_per_epoch": 400, "update_iters": 1, "eval_episodes": 0}}
JSON
expect 0 "" "$mice" sweep "$work/grid.json" --jobs 1
check 'grep -q "\"preset\": \"mice-authors\"" "$work/sw/cpo_SafetyHopperVelocity-v1_s0/config.json"' "sweep run records the preset"
check 'grep -q "\"critic_lr\": 0.001" "$work/sw/pidlag_SafetyHopperVelocity-v1_s0/config.json"' "sweep run of pidlag has the preset's critic lr"
sed 's/"mice-authors"/"nope"/' "$work/grid.json" >"$work/bad.json"
expect 2 "preset.*unknown preset 'nope'" "$mice" sweep "$work/bad.json"

finish
