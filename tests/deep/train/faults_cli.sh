#!/usr/bin/env bash
# faults_cli.sh MICE: what unattended runs meet. A NaN injected into the policy stops the
# run with exit 1 and a message, the last good checkpoint serves eval and resume; a run
# killed with SIGKILL at random moments (before its first checkpoint too) resumes to the
# uninterrupted run's bits; a second process on the same run directory is refused.
set -u
mice=$1
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "${here%/tests/*}/tests/expect.sh"  # $work (removed at exit), failures=0, expect, finish
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$work"' EXIT
args=(--algo pidlag --steps 4000 --seed 7 steps_per_epoch=1000 update_iters=2)
expect 0 "epochs_done +4" "$mice" train "${args[@]}" --out "$work/ref"
strip_time "$work/ref/progress.csv" >"$work/ref.csv"

# Divergence: NaN in the policy after epoch 2's update.
MICE_FAULT_NAN_EPOCH=2 expect 1 "diverged in epoch 2: policy parameter 0 is nan.*last good state \(epoch 1\)" \
  "$mice" train "${args[@]}" --out "$work/nan"
check '! grep -q null "$work/nan/checkpoints/latest.json"' "the checkpoint holds no null"
check '[ "$(($(wc -l <"$work/nan/progress.csv") - 1))" = 1 ]' "progress.csv stops at epoch 1"
expect 0 "return_mean" "$mice" eval "$work/nan" --episodes 1
expect 0 "epochs_done +4" "$mice" train --resume "$work/nan"
strip_time "$work/nan/progress.csv" >"$work/nan.csv"
check 'cmp -s "$work/ref.csv" "$work/nan.csv"' "resumed from the last good checkpoint, equals the unbroken run"
# A learning rate that blows up: exit 1 naming what went non-finite, not a bad-input exit.
expect 1 "training diverged in epoch" "$mice" train --algo pidlag --steps 3000 steps_per_epoch=1000 \
  actor_lr=1e30 --out "$work/lr"

# SIGKILL at random moments, the first right after the run directory appears (before
# any checkpoint); each time resumed; the end equals the unbroken run bit for bit.
slow=(--algo cpo --steps 24000 --seed 3 steps_per_epoch=3000)
expect 0 "epochs_done +8" "$mice" train "${slow[@]}" --out "$work/slow-ref"
"$mice" train "${slow[@]}" --out "$work/k" >/dev/null 2>&1 &
pid=$!
for _ in $(seq 500); do [ -e "$work/k/config.json" ] && break; sleep 0.01; done
kill -9 "$pid"; wait "$pid" 2>/dev/null
check '[ ! -e "$work/k/checkpoints/latest.json" ]' "killed before its first checkpoint"
expect 2 "not empty; choose another --out or use --resume" "$mice" train "${slow[@]}" --out "$work/k"
for delay in 0.7 0.3 1.1; do
  "$mice" train --resume "$work/k" >/dev/null 2>&1 &
  pid=$!
  sleep "$delay"
  kill -9 "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
done
touch "$work/k/.progress.csv.tmp.999999" "$work/k/checkpoints/.latest.json.tmp.999999"
expect 0 "epochs_done +8" "$mice" train --resume "$work/k"
check '[ -z "$(ls -A "$work/k" "$work/k/checkpoints" | grep "\.tmp\.")" ]' "stale temporary files of a dead process removed"
strip_time "$work/slow-ref/progress.csv" >"$work/slow-ref.csv"
strip_time "$work/k/progress.csv" >"$work/k.csv"
check 'cmp -s "$work/slow-ref.csv" "$work/k.csv"' "after 4 kills and resumes: the unbroken run's progress.csv"
check 'cmp -s "$work/slow-ref/checkpoints/latest.json" "$work/k/checkpoints/latest.json"' "and its checkpoint"

# progress.csv on resume: a torn row after the checkpoint's epoch is dropped; a corrupt
# row before it is refused with its line, and nothing is overwritten.
expect 0 "resume_with" "$mice" train "${args[@]}" --out "$work/csv" --stop-after 2
printf '3,3000,1' >>"$work/csv/progress.csv"
expect 0 "epochs_done +3" "$mice" train --resume "$work/csv" --stop-after 1
strip_time "$work/csv/progress.csv" | head -4 >"$work/csv.csv"
head -4 "$work/ref.csv" >"$work/ref4.csv"
check 'cmp -s "$work/ref4.csv" "$work/csv.csv"' "torn last row dropped, epochs 1-3 as in the unbroken run"
sed -i '3s/^2,/2x,/' "$work/csv/progress.csv"
cp "$work/csv/progress.csv" "$work/csv.copy"
expect 2 "progress.csv:3: cell 1 is '2x', not a number" "$mice" train --resume "$work/csv"
check 'cmp -s "$work/csv.copy" "$work/csv/progress.csv"' "corrupt progress.csv left as it was"
# A never-nan column holding nan, and a renamed header: refused naming the column, and
# nothing is overwritten (a Metrics/* cell may be nan: no episode has ended yet).
sed -i '3s/^2x,/2,/' "$work/csv/progress.csv"
cp "$work/csv/progress.csv" "$work/csv.good"
awk -F, -v OFS=, 'NR == 3 { $2 = "nan" } { print }' "$work/csv.good" >"$work/csv/progress.csv"
cp "$work/csv/progress.csv" "$work/csv.copy"
expect 2 "progress.csv:3: column 2 \(TotalEnvSteps\) is nan" "$mice" train --resume "$work/csv"
check 'cmp -s "$work/csv.copy" "$work/csv/progress.csv"' "progress.csv with nan left as it was"
sed '1s/Metrics\/EpRet/Metrics\/EpReturn/' "$work/csv.good" >"$work/csv/progress.csv"
cp "$work/csv/progress.csv" "$work/csv.copy"
expect 2 "progress.csv: its header is not this run's columns.*column 3 is 'Metrics/EpReturn' in the file, 'Metrics/EpRet' in this run" "$mice" train --resume "$work/csv"
check 'cmp -s "$work/csv.copy" "$work/csv/progress.csv"' "progress.csv with a renamed header left as it was"
awk -F, -v OFS=, 'NR == 3 { $3 = "nan" } { print }' "$work/csv.good" >"$work/csv/progress.csv"
expect 0 "epochs_done" "$mice" train --resume "$work/csv" --stop-after 1

# Two processes on one run directory: the second is refused while the first writes.
"$mice" train "${slow[@]}" --out "$work/two" >/dev/null 2>&1 &
pid=$!
for _ in $(seq 500); do [ -e "$work/two/checkpoints/latest.json" ] && break; sleep 0.01; done
expect 2 "^mice: error: [^:]*/two: is being written by another mice process" "$mice" train --resume "$work/two"
wait "$pid"
rc=$?
check '[ "$rc" = 0 ]' "the first run finished undisturbed"

finish
