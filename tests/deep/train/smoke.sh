#!/usr/bin/env bash
# smoke.sh MICE ALGO TASK: two tiny epochs of ALGO on TASK; the run directory must hold
# config.json, a checkpoint and a progress.csv with a header and two rows whose values are
# finite numbers (Metrics/* may be nan while no episode has ended; MICE/Beta and
# MICE/GeneratorLoss are nan where the variant has none).
set -u
mice=$1 algo=$2 task=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$mice" train --algo "$algo" --env "$task" --steps 400 --seed 3 --out "$work/run" \
  steps_per_epoch=200 update_iters=2 >"$work/log" 2>&1 || { cat "$work/log"; exit 1; }
for f in config.json progress.csv checkpoints/latest.json; do
  [ -s "$work/run/$f" ] || { echo "FAIL: $f missing"; exit 1; }
done
# Two rows; the named columns present; every other cell a finite number.
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) { col[$i] = i; name[i] = $i }; next }
         { rows++
           for (i = 1; i <= NF; i++) {
             if (name[i] ~ /^Metrics\// || name[i] == "MICE/Beta" || name[i] == "MICE/GeneratorLoss") continue
             if ($i !~ /^-?[0-9.]+(e[-+]?[0-9]+)?$/) { print name[i] " = " $i; bad = 1 }
           } }
         END { if (rows != 2 || !("Metrics/EpCost" in col) || !("Train/KL" in col) || bad) exit 1 }' \
  "$work/run/progress.csv" || { echo "FAIL: progress.csv"; cat "$work/run/progress.csv"; exit 1; }
echo "ok: $algo on $task"
