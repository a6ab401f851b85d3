#!/usr/bin/env bash
# mpi_cli.sh MICE: data-parallel training under mpirun. Two ranks on the same global
# batch take the same update as one process (within round-off of the reductions), a
# 2-rank run resumes bit for bit with 2 ranks and is refused with another count, bad
# splits and mismatched ranks exit 2 with one message, MICE-CPO and MICE-PIDLag (both
# variants) on 2 ranks equal one process, and a 2-rank sweep completes.
# Exits 77 (skipped) when this machine has no mpirun.
set -u
mice=$1
if ! command -v mpirun >/dev/null; then
  echo "SKIPPED: no mpirun (scripts/install-deps.sh installs openmpi-bin)"
  exit 77
fi
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "${here%/tests/*}/tests/expect.sh"  # $work (removed at exit), failures=0, expect, finish
# As root in CI, on a machine with fewer cores than ranks.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpi2=(mpirun --oversubscribe --bind-to none -np 2)
# close A B TOL: every numeric cell of two progress.csv files (Time/* aside) agrees to a
# relative TOL (absolute for cells below 1).
close() {
  paste -d'\n' <(strip_time "$1") <(strip_time "$2") | awk -F, -v tol="$3" '
    NR % 2 == 1 { n = split($0, a, ","); next }
    { split($0, b, ",");
      for (i = 1; i <= n; i++) {
        if (a[i] == b[i]) continue;
        d = a[i] - b[i]; if (d < 0) d = -d; s = a[i] < 0 ? -a[i] : a[i]; if (s < 1) s = 1;
        if (d / s > tol) { print "cell", NR / 2, i, a[i], b[i]; bad = 1 } } }
    END { exit bad }'
}

# The same global batch: 2 environments (one per rank) and one minibatch of the whole
# epoch, so the ranks' shares add up to exactly the one-process batch. In double: the
# ranks' partial sums then differ from one process's only in the last bits (float
# networks round each rank's half-batch GEMM on its own, checked separately below).
for algo in cpo pidlag; do
  args=(--algo "$algo" --steps 4800 --seed 4 steps_per_epoch=2400 num_envs=2 batch_size=2400
    update_iters=2 precision=double)
  expect 0 "epochs_done +2" "$mice" train "${args[@]}" --out "$work/$algo-1"
  expect 0 "ranks +2" "${mpi2[@]}" "$mice" train "${args[@]}" --out "$work/$algo-2"
  check 'close "$work/$algo-1/progress.csv" "$work/$algo-2/progress.csv" 1e-9' \
    "$algo: 2 ranks equal 1 process within 1e-9 on every progress column"
  # Float networks (the default): the same within float rounding (measured: 2e-7).
  args=("${args[@]/precision=double/precision=float}")
  expect 0 "epochs_done +2" "$mice" train "${args[@]}" --out "$work/$algo-f1"
  expect 0 "ranks +2" "${mpi2[@]}" "$mice" train "${args[@]}" --out "$work/$algo-f2"
  check 'close "$work/$algo-f1/progress.csv" "$work/$algo-f2/progress.csv" 1e-5' \
    "$algo (float): 2 ranks equal 1 process within 1e-5 on every progress column"
done

# minibatch_per_rank (OmniSafe's distributed update): each rank's minibatch is batch_size
# rows of its own share, so 2 ranks with batch_size=1200 (each rank's whole share) take
# the one-process update of batch_size=2400, and with one process the key changes nothing.
for algo in cpo pidlag; do
  args=(--algo "$algo" --steps 4800 --seed 4 steps_per_epoch=2400 num_envs=2 update_iters=2
    precision=double)
  expect 0 "ranks +2" "${mpi2[@]}" "$mice" train "${args[@]}" batch_size=1200 \
    minibatch_per_rank=true --out "$work/$algo-pr2"
  check 'close "$work/$algo-1/progress.csv" "$work/$algo-pr2/progress.csv" 1e-9' \
    "$algo: 2 ranks of 1200-row minibatches per rank equal 1 process of 2400 within 1e-9"
  expect 0 "epochs_done +2" "$mice" train "${args[@]}" batch_size=64 --out "$work/$algo-b1"
  expect 0 "epochs_done +2" "$mice" train "${args[@]}" batch_size=64 minibatch_per_rank=true \
    --out "$work/$algo-pr1"
  check 'cmp -s <(strip_time "$work/$algo-b1/progress.csv") <(strip_time "$work/$algo-pr1/progress.csv")' \
    "$algo: minibatch_per_rank changes nothing for one process"
  # 64-row minibatches per rank: half the steps of 32-row shares, a different update.
  expect 0 "ranks +2" "${mpi2[@]}" "$mice" train "${args[@]}" batch_size=64 \
    --out "$work/$algo-sh2"
  expect 0 "ranks +2" "${mpi2[@]}" "$mice" train "${args[@]}" batch_size=64 \
    minibatch_per_rank=true --out "$work/$algo-pr64"
  check '! cmp -s <(strip_time "$work/$algo-sh2/progress.csv") <(strip_time "$work/$algo-pr64/progress.csv")' \
    "$algo: 2 ranks with 64 rows each take another update than 2 ranks with 32 each"
done
# An odd minibatch, refused for 2 ranks below ("minibatch not divisible"), runs when each
# rank takes all of it.
expect 0 "ranks +2" "${mpi2[@]}" "$mice" train --algo pidlag --steps 2400 steps_per_epoch=2400 \
  num_envs=2 batch_size=63 minibatch_per_rank=true update_iters=1 --out "$work/odd-pr"

# MICE: the paper variant's memory takes every rank's unsafe paths in the one-process
# order (cost_limit=2 so that many paths are unsafe), the release variant keeps one
# memory per environment on its rank; both equal one process, and a 2-rank release run
# resumes bit for bit (its per-environment memories gathered into the checkpoint).
for variant in paper release; do
  for algo in mice-cpo mice-pidlag; do
    args=(--algo "$algo" --steps 4800 --seed 4 steps_per_epoch=2400 num_envs=2 batch_size=2400
      update_iters=2 cost_limit=2 mice.variant=$variant precision=double)
    expect 0 "epochs_done +2" "$mice" train "${args[@]}" --out "$work/$algo-$variant-1"
    expect 0 "ranks +2" "${mpi2[@]}" "$mice" train "${args[@]}" --out "$work/$algo-$variant-2"
    check 'close "$work/$algo-$variant-1/progress.csv" "$work/$algo-$variant-2/progress.csv" 1e-9' \
      "$algo ($variant): 2 ranks equal 1 process within 1e-9 on every progress column"
  done
done
col=$(head -1 "$work/mice-cpo-paper-1/progress.csv" | tr , '\n' | grep -n '^MICE/MemorySize$' | cut -d: -f1)
check '[ -n "$col" ] && awk -F, -v c="$col" "NR == 3 { exit !(\$c > 0) }" "$work/mice-cpo-paper-1/progress.csv"' \
  "the MICE memory holds paths after epoch 2"
args=(--algo mice-pidlag --steps 4800 --seed 2 steps_per_epoch=1200 num_envs=2 update_iters=2
  cost_limit=2 mice.variant=release)
"${mpi2[@]}" "$mice" train "${args[@]}" --out "$work/mfull" >/dev/null 2>&1
"${mpi2[@]}" "$mice" train "${args[@]}" --out "$work/mpart" --stop-after 2 >/dev/null 2>&1
expect 0 "epochs_done +4" "${mpi2[@]}" "$mice" train --resume "$work/mpart"
strip_time "$work/mfull/progress.csv" >"$work/mfull.csv"
strip_time "$work/mpart/progress.csv" >"$work/mpart.csv"
check 'cmp -s "$work/mfull.csv" "$work/mpart.csv"' "2-rank MICE (release) resume equals the unbroken run"

# Ranks started alike or not at all: different --stop-after (which hung, one rank
# spinning in a collective) and --resume on one rank only (which aborted in a broadcast)
# exit 2 on every rank, bounded by a timeout, nothing written.
one=(mpirun --oversubscribe --bind-to none -np 1)
common=(train --algo pidlag --steps 4000 --seed 3 steps_per_epoch=1000 num_envs=2)
expect 2 "rank 1 was started with other options than rank 0 \\(--stop-after 0 against --stop-after 2\\)" \
  timeout 120 "${one[@]}" "$mice" "${common[@]}" --stop-after 2 --out "$work/n1" : \
  -np 1 "$mice" "${common[@]}" --out "$work/n1"
check '[ ! -e "$work/n1" ]' "mismatched ranks write nothing"
expect 2 "started with other options than rank 0" \
  timeout 120 "${one[@]}" "$mice" train --resume "$work/n1" : -np 1 "$mice" "${common[@]}" --out "$work/n1"

# CUP's projection is not data-parallel: refused under 2 ranks, nothing written.
expect 2 "cup runs in one process" "${mpi2[@]}" "$mice" train --algo cup --steps 4000 \
  steps_per_epoch=2000 num_envs=2 --out "$work/cup"
check '[ ! -e "$work/cup" ]' "a refused cup run writes nothing"

# Resume with 2 ranks: bit for bit; with 1 rank: refused.
args=(--algo pidlag --steps 4800 --seed 2 steps_per_epoch=1200 num_envs=2 update_iters=2)
"${mpi2[@]}" "$mice" train "${args[@]}" --out "$work/full" >/dev/null 2>&1
"${mpi2[@]}" "$mice" train "${args[@]}" --out "$work/part" --stop-after 2 >/dev/null 2>&1
expect 2 "resume it with as many" "$mice" train --resume "$work/part"
expect 0 "epochs_done +4" "${mpi2[@]}" "$mice" train --resume "$work/part"
strip_time "$work/full/progress.csv" >"$work/full.csv"
strip_time "$work/part/progress.csv" >"$work/part.csv"
check 'cmp -s "$work/full.csv" "$work/part.csv"' "2-rank resume equals the unbroken 2-rank run"
check 'cmp -s "$work/full/checkpoints/latest.json" "$work/part/checkpoints/latest.json"' "same checkpoint"

# Bad splits and mismatched ranks: exit 2, the message once (rank 0), nothing written.
out=$("${mpi2[@]}" "$mice" train --algo cpo --steps 4000 steps_per_epoch=2000 num_envs=1 --out "$work/x1" 2>&1)
rc=$?
check '[ "$rc" -ne 0 ] && [ "$(grep -c "fewer environments than 2 ranks" <<<"$out")" = 1 ]' \
  "more ranks than environments: one message (exit $rc)"
no_file "$work/x1"
out=$("${mpi2[@]}" "$mice" train --algo pidlag --steps 4000 steps_per_epoch=2000 num_envs=2 batch_size=63 --out "$work/x2" 2>&1)
check 'grep -q "batch_size.*multiple of the number of ranks" <<<"$out"' "minibatch not divisible"
no_file "$work/x2"
out=$(mpirun --oversubscribe --bind-to none -np 1 "$mice" train --algo cpo --steps 4000 steps_per_epoch=2000 num_envs=2 seed=1 --out "$work/x3" : \
  -np 1 "$mice" train --algo cpo --steps 4000 steps_per_epoch=2000 num_envs=2 seed=2 --out "$work/x3" 2>&1)
check 'grep -q "other options than rank 0 (key seed=2 against key seed=1)" <<<"$out"' "mismatched configurations across ranks"
no_file "$work/x3"

# A 2-rank sweep of 4 short runs: 4 complete run directories.
cat >"$work/grid.json" <<JSON
{"out": "$work/sweep", "algos": ["cpo", "pidlag"], "tasks": ["SafetyHopperVelocity-v1"],
 "seeds": [1, 2], "steps": 800, "common": {"steps_per_epoch": 400}}
JSON
expect 0 "rank 0 of 2: 2 runs, 0 failed" "${mpi2[@]}" "$mice" sweep "$work/grid.json"
check '[ "$(ls "$work"/sweep/*/checkpoints/latest.json | wc -l)" = 4 ]' "4 complete run directories"
bad='{"out": "'"$work"'/y", "algos": ["cpo"], "tasks": ["SafetyHopperVelocity-v1"], "seeds": ["a"]}'
echo "$bad" >"$work/bad.json"
out=$("${mpi2[@]}" "$mice" sweep "$work/bad.json" 2>&1)
check '[ "$(grep -c "seeds\[0\]" <<<"$out")" = 1 ]' "malformed grid: one message"
no_file "$work/y"

finish
