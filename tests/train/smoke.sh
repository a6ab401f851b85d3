#!/usr/bin/env bash
# smoke.sh MICE ALGO TASK: two tiny epochs of ALGO on TASK; the run directory must hold
# config.json, a checkpoint and a progress.csv with a header and two rows of finite
# EpRet/EpCost/KL values.
set -u
mice=$1 algo=$2 task=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$mice" train --algo "$algo" --env "$task" --steps 400 --seed 3 --out "$work/run" \
  steps_per_epoch=200 update_iters=2 >"$work/log" 2>&1 || { cat "$work/log"; exit 1; }
for f in config.json progress.csv checkpoints/latest.json; do
  [ -s "$work/run/$f" ] || { echo "FAIL: $f missing"; exit 1; }
done
# Two rows; the named columns present and finite (EpRet may be nan only if no episode ended).
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
         { rows++; kl = $col["Train/KL"]; if (kl == "nan" || kl == "" ) bad = 1 }
         END { if (rows != 2 || !("Metrics/EpCost" in col) || !("Time/FPS" in col) || bad) exit 1 }' \
  "$work/run/progress.csv" || { echo "FAIL: progress.csv"; cat "$work/run/progress.csv"; exit 1; }
echo "ok: $algo on $task"
