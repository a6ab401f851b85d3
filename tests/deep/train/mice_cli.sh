#!/usr/bin/env bash
# mice_cli.sh MICE: MICE-CPO and MICE-PIDLag on the command line. With h = 0 (and the
# release variant's factor 0) they reproduce CPO and PIDLag bit for bit apart from the
# MICE and time columns; the estimation error leaves a run's training untouched; a killed
# and resumed MICE run equals the uninterrupted one; bad MICE keys exit 2 writing nothing.
set -u
mice=$1
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "${here%/tests/*}/tests/expect.sh"  # $work (removed at exit), failures=0, expect, finish

base=(--env SafetyHopperVelocity-v1 --steps 1200 --seed 4 steps_per_epoch=400 update_iters=2)

# h = 0: the base algorithm, bit for bit (progress.csv without Time/* and MICE/*).
expect 0 "epochs_done +3" "$mice" train --algo cpo "${base[@]}" --out "$work/cpo"
expect 0 "epochs_done +3" "$mice" train --algo mice-cpo "${base[@]}" mice.h=0 --out "$work/mcpo0"
expect 0 "epochs_done +3" "$mice" train --algo pidlag "${base[@]}" --out "$work/pid"
expect 0 "epochs_done +3" "$mice" train --algo mice-pidlag "${base[@]}" mice.h=0 --out "$work/mpid0"
expect 0 "epochs_done +3" "$mice" train --algo mice-pidlag "${base[@]}" mice.variant=release \
  mice.release_factor=0 --out "$work/mpidr0"
for pair in "cpo mcpo0" "pid mpid0" "pid mpidr0"; do
  set -- $pair
  strip_cols "$work/$1/progress.csv" '^(Time|MICE)/' >"$work/$1.csv"
  strip_cols "$work/$2/progress.csv" '^(Time|MICE)/' >"$work/$2.csv"
  same "$work/$1.csv" "$work/$2.csv"
done
check "[ -s '$work/mcpo0/intrinsic_by_step.csv' ]" "MICE run writes intrinsic_by_step.csv"
check "grep -q 'MICE/CiMean' '$work/mcpo0/progress.csv'" "MICE columns in progress.csv"
# With h > 0 the run differs from CPO.
expect 0 "epochs_done +3" "$mice" train --algo mice-cpo "${base[@]}" --out "$work/mcpo"
strip_cols "$work/mcpo/progress.csv" '^(Time|MICE)/' >"$work/mcpo.csv"
if cmp -s "$work/cpo.csv" "$work/mcpo.csv"; then echo "FAIL: h ignored"; failures=$((failures + 1)); fi

# The estimation error uses its own episodes and streams: training is unchanged.
expect 0 "epochs_done +3" "$mice" train --algo cpo "${base[@]}" estimation_error_every=2 \
  estimation_error_episodes=2 --out "$work/cpo-est"
strip_cols "$work/cpo-est/progress.csv" '^(Time|Estimate)/' >"$work/cpo-est.csv"
same "$work/cpo.csv" "$work/cpo-est.csv"
check "awk -F, 'NR == 3' '$work/cpo-est/progress.csv' | grep -qv nan" "estimate at epoch 2"

# Resume: stopped after one epoch and resumed equals the uninterrupted run, both variants.
for variant in paper release; do
  for algo in mice-cpo mice-pidlag; do
    args=(--algo "$algo" "${base[@]}" mice.variant=$variant mice.capacity=4 mice.release_k=2)
    expect 0 "epochs_done +3" "$mice" train "${args[@]}" --out "$work/$algo-$variant-a"
    expect 0 "resume_with" "$mice" train "${args[@]}" --out "$work/$algo-$variant-r" --stop-after 1
    expect 0 "epochs_done +3" "$mice" train --resume "$work/$algo-$variant-r"
    for f in progress.csv intrinsic_by_step.csv; do
      strip_time "$work/$algo-$variant-a/$f" >"$work/a.csv"
      strip_time "$work/$algo-$variant-r/$f" >"$work/r.csv"
      same "$work/a.csv" "$work/r.csv"
    done
    same "$work/$algo-$variant-a/checkpoints/latest.json" "$work/$algo-$variant-r/checkpoints/latest.json"
  done
done

# The TD3-style cost critic: another run, its own loss column, bit-exact resume.
args=(--algo mice-cpo "${base[@]}" td3_cost_critic=true)
expect 0 "epochs_done +3" "$mice" train "${args[@]}" --out "$work/td3-a"
expect 0 "resume_with" "$mice" train "${args[@]}" --out "$work/td3-r" --stop-after 2
expect 0 "epochs_done +3" "$mice" train --resume "$work/td3-r"
check "grep -q 'Loss/CostCritic2' '$work/td3-a/progress.csv'" "td3: Loss/CostCritic2 logged"
strip_cols "$work/td3-a/progress.csv" '^(Time|MICE|Loss)/' >"$work/td3.csv"
strip_cols "$work/mcpo/progress.csv" '^(Time|MICE|Loss)/' >"$work/mcpo-noloss.csv"
if cmp -s "$work/td3.csv" "$work/mcpo-noloss.csv"; then echo "FAIL: td3 ignored"; failures=$((failures + 1)); fi
same "$work/td3-a/checkpoints/latest.json" "$work/td3-r/checkpoints/latest.json"

# Bad MICE input: one message naming the key, exit 2, nothing written.
expect 2 "mice.variant.*unknown value 'papr'" "$mice" train --algo mice-cpo mice.variant=papr --out "$work/b1"
expect 2 "mice.capacity.*\[1, 1000000\], got 0" "$mice" train --algo mice-cpo mice.capacity=0 --out "$work/b2"
expect 2 "mice.h.*>= 0" "$mice" train --algo mice-pidlag mice.h=-0.1 --out "$work/b3"
expect 2 "unknown key 'mice.h' for cpo" "$mice" train --algo cpo mice.h=0.5 --out "$work/b4"
expect 2 "unknown key 'mice.constant' for pidlag" "$mice" train --algo pidlag mice.constant=5 --out "$work/b5"
expect 2 "mice.constant.*>= 0" "$mice" train --algo mice-cpo mice.constant=-5 --out "$work/b6"
expect 2 "mice.constraint_offset.*unknown value" "$mice" train --algo mice-cpo mice.constraint_offset=half --out "$work/b7"
expect 2 "mice.h.*finite" "$mice" train --algo mice-cpo mice.h=nan --out "$work/b8"
expect 2 "estimation_error_episodes" "$mice" train --algo cpo estimation_error_episodes=0 --out "$work/b9"
# Sizes beyond the stated limits are refused before anything is allocated.
expect 2 "mice.capacity.*\[1, 1000000\]" "$mice" train --algo mice-cpo mice.capacity=1e12 --out "$work/b10"
expect 2 "window_lens.*\[1, 10000000\]" "$mice" train --algo cpo window_lens=1e12 --out "$work/b11"
expect 2 "num_envs.*\[1, 4096\]" "$mice" train --algo pidlag num_envs=1e9 --out "$work/b12"
expect 2 "steps_per_epoch.*\[1, 10000000\]" "$mice" train --algo cpo steps_per_epoch=1e12 --out "$work/b13"
for b in b1 b2 b3 b4 b5 b6 b7 b8 b9 b10 b11 b12 b13; do no_file "$work/$b"; done
finish
