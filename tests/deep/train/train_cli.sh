#!/usr/bin/env bash
# train_cli.sh MICE: determinism, bit-exact resume, evaluation and bad input of
# `mice train` / `mice eval` (exit 2, nothing overwritten).
set -u
mice=$1
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "${here%/tests/*}/tests/expect.sh"  # $work (removed at exit), failures=0, expect, finish


for algo in cpo pidlag ppo-simmerpid; do
  args=(--algo "$algo" --env SafetyHopperVelocity-v1 --steps 1200 --seed 5 steps_per_epoch=400 update_iters=3)
  # Determinism: the same seed twice gives the same progress (time columns aside).
  expect 0 "epochs_done +3" "$mice" train "${args[@]}" --out "$work/$algo-a"
  expect 0 "epochs_done +3" "$mice" train "${args[@]}" --out "$work/$algo-b"
  strip_time "$work/$algo-a/progress.csv" >"$work/$algo-a.csv"
  strip_time "$work/$algo-b/progress.csv" >"$work/$algo-b.csv"
  same "$work/$algo-a.csv" "$work/$algo-b.csv"
  same "$work/$algo-a/checkpoints/latest.json" "$work/$algo-b/checkpoints/latest.json"
  # A different seed gives a different run.
  expect 0 "epochs_done +3" "$mice" train "${args[@]}" --out "$work/$algo-s" seed=6
  strip_time "$work/$algo-s/progress.csv" >"$work/$algo-s.csv"
  if cmp -s "$work/$algo-a.csv" "$work/$algo-s.csv"; then echo "FAIL: seed ignored"; failures=$((failures + 1)); fi
  # Resume: stopped after one epoch, resumed, equals the uninterrupted run bit for bit.
  expect 0 "resume_with" "$mice" train "${args[@]}" --out "$work/$algo-r" --stop-after 1
  expect 0 "epochs_done +3" "$mice" train --resume "$work/$algo-r"
  strip_time "$work/$algo-r/progress.csv" >"$work/$algo-r.csv"
  same "$work/$algo-a.csv" "$work/$algo-r.csv"
  same "$work/$algo-a/checkpoints/latest.json" "$work/$algo-r/checkpoints/latest.json"
  # Evaluation of the saved policy.
  expect 0 "return_mean" "$mice" eval "$work/$algo-a" --episodes 2
  expect 0 '"cost_mean"' "$mice" eval "$work/$algo-a" --episodes 1 --deterministic --json
done

# Precision: double differs from the float default; a run directory without the key
# (written before it existed, in double) resumes in double, bit for bit.
args=(--algo cpo --env SafetyHopperVelocity-v1 --steps 1200 --seed 5 steps_per_epoch=400 update_iters=3)
expect 0 "epochs_done +3" "$mice" train "${args[@]}" --out "$work/dbl" precision=double
strip_time "$work/dbl/progress.csv" >"$work/dbl.csv"
if cmp -s "$work/cpo-a.csv" "$work/dbl.csv"; then echo "FAIL: precision ignored"; failures=$((failures + 1)); fi
expect 0 "resume_with" "$mice" train "${args[@]}" --out "$work/dbl-old" precision=double --stop-after 1
sed -i '/"precision": "double",/d' "$work/dbl-old/config.json"
# (an older build's checkpoint: no precision key and no checksum)
sed -i 's/"precision":"double",//; s/,"checksum":"fnv1a64:[0-9a-f]*"//' "$work/dbl-old/checkpoints/latest.json"
check '! grep -q precision "$work/dbl-old/config.json" "$work/dbl-old/checkpoints/latest.json"' \
  "config.json and checkpoint without the precision key"
expect 0 "epochs_done +3" "$mice" train --resume "$work/dbl-old"
strip_time "$work/dbl-old/progress.csv" >"$work/dbl-old.csv"
same "$work/dbl.csv" "$work/dbl-old.csv"
# A key added later (minibatch_per_rank) missing from an older run directory: its default.
expect 0 "resume_with" "$mice" train "${args[@]}" --out "$work/key-old" --stop-after 1
sed -i '/"minibatch_per_rank": false,/d' "$work/key-old/config.json"
sed -i 's/"minibatch_per_rank":false,//; s/,"checksum":"fnv1a64:[0-9a-f]*"//' "$work/key-old/checkpoints/latest.json"
check '! grep -q minibatch_per_rank "$work/key-old/config.json" "$work/key-old/checkpoints/latest.json"' \
  "config.json and checkpoint without the minibatch_per_rank key"
expect 0 "epochs_done +3" "$mice" train --resume "$work/key-old"
strip_time "$work/key-old/progress.csv" >"$work/key-old.csv"
same "$work/cpo-a.csv" "$work/key-old.csv"

# The evaluation protocol (docs/deep.md "Evaluation"): eval.csv and eval.json after the
# last epoch by default and every eval_every epochs; it does not change training.
args=(--algo cpo --env SafetyHopperVelocity-v1 --steps 1200 --seed 5 steps_per_epoch=400 update_iters=3)
check '[ -s "$work/cpo-a/eval.json" ] && [ "$(wc -l <"$work/cpo-a/eval.csv")" -eq 2 ]' "default: one evaluation, after the last epoch"
expect 0 "epochs_done +3" "$mice" train "${args[@]}" --out "$work/ev-off" eval_episodes=0
check '[ ! -e "$work/ev-off/eval.csv" ] && [ ! -e "$work/ev-off/eval.json" ]' "eval_episodes=0: no evaluation files"
strip_time "$work/ev-off/progress.csv" >"$work/ev-off.csv"
same "$work/cpo-a.csv" "$work/ev-off.csv"
expect 0 "eval_epoch +3" "$mice" train "${args[@]}" --out "$work/ev-all" eval_every=1
strip_time "$work/ev-all/progress.csv" >"$work/ev-all.csv"
same "$work/cpo-a.csv" "$work/ev-all.csv"
check '[ "$(wc -l <"$work/ev-all/eval.csv")" -eq 4 ]' "eval_every=1: three evaluations"
# The evaluation after epoch 3 does not depend on the earlier ones.
tail -n 1 "$work/cpo-a/eval.csv" | cut -d, -f1-13 >"$work/ev-last-a"
tail -n 1 "$work/ev-all/eval.csv" | cut -d, -f1-13 >"$work/ev-last-all"
same "$work/ev-last-a" "$work/ev-last-all"
# The mean-action evaluation equals `mice eval` of the saved checkpoint with the same seed.
seed=$(grep -o '"seed": [0-9]*' "$work/cpo-a/eval.json" | grep -o '[0-9]*$')
want=$(grep -o '"return_mean": [-0-9.e+]*' "$work/cpo-a/eval.json" | head -n 1)
got=$("$mice" eval "$work/cpo-a" --seed "$seed" --episodes 10 --deterministic --json | grep -o '"return_mean": [-0-9.e+]*')
check '[ -n "$want" ] && [ "$want" = "$got" ]' "in-training evaluation = mice eval of the checkpoint ($want)"
# Resume: an evaluation row of an epoch past the checkpoint (a kill between the two
# writes) is dropped and redone; the files end as an unbroken run's.
expect 0 "resume_with" "$mice" train "${args[@]}" --out "$work/ev-r" eval_every=1 --stop-after 2
tail -n 1 "$work/ev-r/eval.csv" | sed 's/^2,/3,/; s/,[^,]*,/,999,/' >>"$work/ev-r/eval.csv"
expect 0 "eval_epoch +3" "$mice" train --resume "$work/ev-r"
strip_time "$work/ev-r/eval.csv" >"$work/ev-r.eval"
strip_time "$work/ev-all/eval.csv" >"$work/ev-all.eval"
same "$work/ev-all.eval" "$work/ev-r.eval"
# A corrupt eval.csv is refused with its line on resume.
expect 0 "resume_with" "$mice" train "${args[@]}" --out "$work/ev-c" eval_every=1 --stop-after 2
sed -i '2s/^1,/x,/' "$work/ev-c/eval.csv"
expect 2 "eval.csv:2.*not a number" "$mice" train --resume "$work/ev-c"
# mice plot reports the groups' last common evaluation.
expect 0 '"mean_action"' "$mice" plot "$work/cpo-a" "$work/ev-all" --json -o "$work/ev.png"
expect 2 "key eval_every.*>= 0" "$mice" train --algo cpo eval_every=-1 --out "$work/x41"
expect 2 "key eval_episodes.*\[0, 100000\]" "$mice" train --algo pidlag eval_episodes=100001 --out "$work/x42"
no_file "$work/x41"; no_file "$work/x42"

# Threads: 1 and 2 threads give the same run (two environments, epochs of 2,400 rows, so
# that the whole-batch passes span several blocks and the networks train as tasks).
for algo in cpo pidlag; do
  args=(--algo "$algo" --steps 4800 --seed 3 steps_per_epoch=2400 num_envs=2 update_iters=2)
  expect 0 "epochs_done +2" "$mice" train "${args[@]}" --out "$work/$algo-t1" threads=1
  expect 0 "epochs_done +2" "$mice" train "${args[@]}" --out "$work/$algo-t2" threads=2
  strip_time "$work/$algo-t1/progress.csv" >"$work/$algo-t1.csv"
  strip_time "$work/$algo-t2/progress.csv" >"$work/$algo-t2.csv"
  same "$work/$algo-t1.csv" "$work/$algo-t2.csv"
done

# The training benchmark reports both rates, their ratio (and its range over the epochs,
# each against the raw stepping just before and after it) and the peak RSS.
expect 0 '"ratio"' "$mice" bench train --algo pidlag --steps 2400 --threads 2 --envs 2 \
  steps_per_epoch=1200 update_iters=1 --json
expect 0 '"epoch_ratio_max"' "$mice" bench train --algo cpo --steps 2400 steps_per_epoch=1200 --json
expect 0 "peak_rss_mb" "$mice" bench train --algo cpo --steps 1200 steps_per_epoch=1200
expect 2 "at least one epoch" "$mice" bench train --algo cpo --steps 100

# Learning curves of the two seeds of each algorithm (a picture when gnuplot exists).
expect 0 "2 +cpo SafetyHopperVelocity-v1 +1200" "$mice" plot "$work/cpo-a" "$work/cpo-s" "$work/pidlag-a" -o "$work/curves.png"
if command -v gnuplot >/dev/null; then
  [ -s "$work/curves.png" ] && echo "ok: curves.png" || { echo "FAIL: no curves.png"; failures=$((failures + 1)); }
fi
expect 0 '"ep_cost_mean"' "$mice" plot "$work/pidlag-a" --json -o "$work/p2.png"
expect 2 "pidlag-a/: is given twice \(one run would count as two seeds\)" "$mice" plot "$work/pidlag-a" "$work/pidlag-a/" --json -o "$work/p3.png"
no_file "$work/p3.png"

# Bad input: exit 2 with a message naming the problem; nothing written or overwritten.
run=$work/cpo-a
cp "$run/checkpoints/latest.json" "$work/latest.copy"
cp "$run/progress.csv" "$work/progress.copy"
expect 2 "unknown algorithm 'ppo'" "$mice" train --algo ppo --out "$work/x1"
no_file "$work/x1"
expect 2 "unknown key 'clip' for cpo" "$mice" train --algo cpo clip=0.2 --out "$work/x2"
no_file "$work/x2"
expect 2 "key cg_iters.*expected an integer, got 'abc'" "$mice" train --algo cpo cg_iters=abc --out "$work/x3"
expect 2 "key gamma.*finite" "$mice" train --algo pidlag gamma=nan --out "$work/x4"
expect 2 "key gamma.*\[0, 1\)" "$mice" train --algo pidlag gamma=1 --out "$work/x5"
expect 2 "key kl_early_stop.*true or false" "$mice" train --algo pidlag kl_early_stop=maybe --out "$work/x6"
expect 2 "argument 'actor_lr=0.0003'.*key actor_lr is given twice \(first as 'actor_lr=0.001'\)" "$mice" train --algo pidlag actor_lr=0.001 actor_lr=0.0003 --out "$work/x6b"
no_file "$work/x6b"
expect 2 "unknown task|SafetyHopperVelocity" "$mice" train --algo cpo --env SafetyHoperVelocity-v1 --out "$work/x7"
no_file "$work/x7"
expect 2 "--steps: 0 is out of range" "$mice" train --algo cpo --steps 0 --out "$work/x10"
no_file "$work/x10"
expect 2 "--seed: -2 is out of range" "$mice" train --algo pidlag --seed -2 --out "$work/x11"
echo '{"cg_iters": "many"}' >"$work/bad-config.json"
expect 2 "bad-config.json.*cg_iters.*integer" "$mice" train --algo cpo --config "$work/bad-config.json" --out "$work/x8"
# Integers on the command line: refused, never clamped; scientific notation accepted.
expect 2 "--steps: 1e20 is out of range" "$mice" train --algo cpo --steps 1e20 --out "$work/x21"
expect 2 "--seed: 18446744073709551616 is out of range" "$mice" train --algo cpo --seed 18446744073709551616 --out "$work/x22"
expect 2 "--steps: '2.5' is not an integer" "$mice" train --algo cpo --steps 2.5 --out "$work/x23"
expect 2 "--stop-after: -1 is out of range" "$mice" train --algo cpo --stop-after -1 --out "$work/x24"
no_file "$work/x21"; no_file "$work/x22"; no_file "$work/x23"; no_file "$work/x24"
expect 0 '"train_env_steps": 1200' "$mice" bench train --algo cpo --steps 1.2e3 steps_per_epoch=1200 --json
echo '{"gamma": 0.9, "lam": 0.9, "gamma": 0.8}' >"$work/dup-config.json"
expect 2 "dup-config.json.*duplicate key 'gamma'" "$mice" train --algo cpo --config "$work/dup-config.json" --out "$work/x31"
no_file "$work/x31"
echo '{"critic_lr": 1e400}' >"$work/big-config.json"
expect 2 "big-config.json.*number overflow parsing '1e400'" "$mice" train --algo cpo --config "$work/big-config.json" --out "$work/x32"
no_file "$work/x32"
expect 2 "already exists and is not empty" "$mice" train --algo cpo --out "$run"
same "$run/checkpoints/latest.json" "$work/latest.copy"
mkdir -p "$work/notarun"
expect 2 "not a run directory" "$mice" train --resume "$work/notarun"
expect 2 "not a run directory" "$mice" eval "$work/notarun"
expect 2 "--resume: takes the run's own configuration" "$mice" train --resume "$run" --algo cpo
# A corrupt (truncated) checkpoint: clear error, the run directory untouched.
head -c 1000 "$work/latest.copy" >"$run/checkpoints/latest.json"
cp "$run/checkpoints/latest.json" "$work/truncated.copy"
expect 2 "latest.json" "$mice" train --resume "$run"
same "$run/checkpoints/latest.json" "$work/truncated.copy"
same "$run/progress.csv" "$work/progress.copy"
expect 2 "latest.json" "$mice" eval "$run"
# A damaged checkpoint (one digit of a weight changed; the JSON stays valid) and an
# edited one (the critic's lr, an unknown member, the epoch rewound): refused by resume
# and eval, naming the field; with the checksum removed too, the settings checks still
# refuse the lr, the unknown member and the epoch.
damage() {  # SED-EXPRESSION [strip]: the copy of the good checkpoint, edited
  sed -e "$1" "$work/latest.copy" >"$run/checkpoints/latest.json"
  [ "${2:-}" = strip ] && sed -i 's/,"checksum":"fnv1a64:[0-9a-f]*"//' "$run/checkpoints/latest.json"
  cmp -s "$run/checkpoints/latest.json" "$work/latest.copy" && { echo "FAIL: damage($1) changed nothing"; failures=$((failures + 1)); }
  return 0
}
check 'grep -q "\"checksum\":\"fnv1a64:" "$work/latest.copy"' "the checkpoint carries its checksum"
# One digit of the first log-std value changed (the JSON stays valid).
python3 -c '
import re, sys
t = open(sys.argv[1]).read()
m = re.search(r"\"log_std\":\[-?[0-9.]*?([0-9])[,\]e]", t)
i = m.start(1)
open(sys.argv[2], "w").write(t[:i] + str((int(t[i]) + 1) % 10) + t[i + 1:])' "$work/latest.copy" "$run/checkpoints/latest.json"
expect 2 "latest.json.checksum: does not match" "$mice" train --resume "$run"
expect 2 "latest.json.checksum: does not match" "$mice" eval "$run"
same "$run/progress.csv" "$work/progress.copy"
damage 's/"lr":0.001,/"lr":0.01,/' strip
expect 2 "_opt: has other Adam settings than config.json" "$mice" train --resume "$run"
damage 's/{"agent":/{"extra":1,"agent":/' strip
expect 2 "latest.json.extra: is not a field of a checkpoint" "$mice" eval "$run"
damage 's/"epoch":3,"format"/"epoch":2,"format"/' strip
expect 2 "latest.json.total_env_steps: is not epoch x steps_per_epoch" "$mice" train --resume "$run"
damage 's/"epoch":3,"format"/"epoch":2,"format"/; s/"total_env_steps":1200/"total_env_steps":800/' strip
expect 2 "normalizer.count: is 1203, but 2 epochs of this configuration push 802" "$mice" train --resume "$run"
same "$run/progress.csv" "$work/progress.copy"
# A checkpoint of another configuration.
cp "$work/pidlag-a/checkpoints/latest.json" "$run/checkpoints/latest.json"
expect 2 "another configuration|not a mice checkpoint|algo" "$mice" train --resume "$run"
expect 2 "not a run directory" "$mice" plot "$work/notarun" -o "$work/x9.png"
no_file "$work/x9.png"
expect 2 "--episodes: 0 is out of range" "$mice" eval "$work/pidlag-a" --episodes 0
# Per-episode evaluation values: eval.json's returns / costs / lengths match its means,
# eval.csv has them as columns; an eval.csv without them (an older build) resumes, its
# old rows padded with nan.
args=(--algo cpo --env SafetyHopperVelocity-v1 --steps 1200 --seed 5 steps_per_epoch=400 update_iters=3)
expect 0 "eval_epoch +3" "$mice" train "${args[@]}" --out "$work/ep" eval_every=1 eval_episodes=3
check 'python3 -c "
import json, sys
j = json.load(open(sys.argv[1]))
for mode in (\"mean_action\", \"sampled\"):
    m = j[mode]
    assert len(m[\"returns\"]) == 3 and len(m[\"costs\"]) == 3 and len(m[\"lengths\"]) == 3, m
    assert abs(sum(m[\"returns\"]) / 3 - m[\"return_mean\"]) < 1e-9, m
    assert abs(sum(m[\"costs\"]) / 3 - m[\"cost_mean\"]) < 1e-9, m
" "$work/ep/eval.json"' "eval.json keeps each episode, and their mean is the reported mean"
check 'head -n 1 "$work/ep/eval.csv" | grep -q "Eval/MeanAction/EpRet/2,.*Eval/Sampled/EpCost/0"' "eval.csv has per-episode columns"
expect 0 "resume_with" "$mice" train "${args[@]}" --out "$work/ep-old" eval_every=1 eval_episodes=3 --stop-after 1
python3 - "$work/ep-old/eval.csv" <<'PY'
import sys
lines = open(sys.argv[1]).read().splitlines()
keep = [i for i, h in enumerate(lines[0].split(",")) if h.count("/") < 3]
open(sys.argv[1], "w").write("".join(",".join(l.split(",")[i] for i in keep) + "\n" for l in lines))
PY
check '! grep -q "EpRet/0" "$work/ep-old/eval.csv"' "an eval.csv of the older format"
expect 0 "epochs_done +3" "$mice" train --resume "$work/ep-old"
check '[ "$(sed -n 2p "$work/ep-old/eval.csv" | grep -o nan | wc -l)" -eq 18 ] && [ "$(wc -l <"$work/ep-old/eval.csv")" -eq 4 ]' "older rows padded with nan, new rows complete"

# A start killed while config.json was being written leaves only the lock and a temporary
# file: that folder counts as new for --out (the leftover removed), and --resume says so.
mkdir -p "$work/killed" "$work/killed2"
touch "$work/killed/.lock" "$work/killed/.config.json.tmp.4242" "$work/killed2/.lock" "$work/killed2/.config.json.tmp.7"
expect 2 "holds no run yet .*start it anew with --out" "$mice" train --resume "$work/killed2"
expect 0 "checkpoint" "$mice" train --algo pidlag --steps 400 steps_per_epoch=200 update_iters=2 --out "$work/killed"
check '[ -s "$work/killed/config.json" ] && [ ! -e "$work/killed/.config.json.tmp.4242" ]' "the unfinished start's folder was taken as new"

# The policy steps' settings are checked by the key table, naming the key (exit 2).
expect 2 "key cg_iters: must be in \\[1, 1000\\], got 0" "$mice" train --algo cpo --steps 4000 cg_iters=0 --out "$work/bad1"
expect 2 "key actor_lr: must be > 0, got -1" "$mice" train --algo pidlag --steps 4000 actor_lr=-1 --out "$work/bad2"
expect 2 "key line_search_decay: must be in \\(0, 1\\), got 1" "$mice" train --algo trpo-lag --steps 4000 line_search_decay=1 --out "$work/bad3"
expect 2 "key lambda_lr: must be > 0, got 0" "$mice" train --algo ppo-lag --steps 4000 lambda_lr=0 --out "$work/bad4"
check '[ ! -e "$work/bad1" ] && [ ! -e "$work/bad4" ]' "a refused configuration writes nothing"

# TRPO-Lag's step (deep/algos/trpo.cpp): every accepted step keeps the mean KL within the
# trust region and does not lower the surrogate; resume is bit for bit as for the others.
expect 0 "checkpoint" "$mice" train --algo trpo-lag --steps 6000 --seed 2 steps_per_epoch=2000 --out "$work/trpo"
check 'python3 -c "
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 3, rows
for r in rows:
    if int(float(r[\"Misc/AcceptanceStep\"])) > 0:
        assert float(r[\"Train/KL\"]) <= 0.01, r
        assert float(r[\"Loss/Surrogate\"]) >= 0, r
    assert float(r[\"Train/Lagrange\"]) >= 0, r
" "$work/trpo/progress.csv"' "trpo-lag: accepted steps inside the trust region, surrogate not lowered"
expect 0 "resume_with" "$mice" train --algo trpo-lag --steps 6000 --seed 2 steps_per_epoch=2000 --out "$work/trpo2" --stop-after 1
expect 0 "epochs_done +3" "$mice" train --resume "$work/trpo2"
check 'cmp -s "$work/trpo/checkpoints/latest.json" "$work/trpo2/checkpoints/latest.json"' "trpo-lag resumed equals unbroken"

# CUP (deep/algos/cup.cpp): CUP.yaml's defaults (target_kl 0.01, lambda in [0, 2]); its
# projection stops its passes once KL(pi' || pi) exceeds target_kl (or runs them all
# below it); resume is bit for bit.
expect 0 "target_kl +double 0.01" "$mice" train --algo cup --list-keys
expect 0 "lagrangian_upper_bound +double 2.0" "$mice" train --algo cup --list-keys
expect 0 "checkpoint" "$mice" train --algo cup --steps 6000 --seed 2 steps_per_epoch=2000 --out "$work/cup"
check 'python3 -c "
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 3, rows
for r in rows:
    passes, kl = int(float(r[\"Train/SecondStepStopIter\"])), float(r[\"Train/SecondStepKL\"])
    assert (passes < 40 and kl > 0.01) or (passes == 40 and kl <= 0.01), r
    assert 0 <= float(r[\"Train/Lagrange\"]) <= 2, r
" "$work/cup/progress.csv"' "cup: the projection's KL early stop, lambda in [0, 2]"
expect 0 "resume_with" "$mice" train --algo cup --steps 6000 --seed 2 steps_per_epoch=2000 --out "$work/cup2" --stop-after 1
expect 0 "epochs_done +3" "$mice" train --resume "$work/cup2"
check 'cmp -s "$work/cup/checkpoints/latest.json" "$work/cup2/checkpoints/latest.json"' "cup resumed equals unbroken"

finish
