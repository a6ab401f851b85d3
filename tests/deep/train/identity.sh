#!/usr/bin/env bash
# identity.sh MICE FIXTURES [--record]: runs of 40,000 steps of every algorithm (CPO,
# PIDLag, MICE-CPO in both variants, MICE-PIDLag, and MICE-CPO in the mice-authors
# preset) must give the progress.csv (less its Time/* columns) and the final checkpoint
# (its SHA-256) stored in FIXTURES, which were recorded before the deep update was
# restructured (issue: an algorithm is one file). This is a regression test: the stored
# values are what the code produced then, not an independent computation.
#
# Bits depend on the instructions the compiler emitted for this CPU (-march=native) and
# on the build flags (the test build: -O2, assertions on), so the fixtures hold the CPU
# flags they were recorded on; on another CPU the test is skipped (exit 77). --record
# writes the fixtures anew (only for a change whose new numbers are explained).
set -u
mice=$1 fixtures=$2 record=${3:-}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "${here%/tests/*}/tests/expect.sh"  # $work, failures, finish

cpu=$(grep -m1 '^flags' /proc/cpuinfo | tr ' ' '\n' | sort | sha256sum | cut -c1-16)
if [ "$record" = "--record" ]; then
  mkdir -p "$fixtures"
  echo "$cpu" >"$fixtures/cpu_flags.sha256"
elif [ "$(cat "$fixtures/cpu_flags.sha256")" != "$cpu" ]; then
  echo "skipped: the fixtures were recorded on a CPU with other instruction flags"
  exit 77
fi

# progress.csv without the Time/* columns (wall-clock times differ run to run).
strip_time() {
  python3 -c '
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
keep = [i for i, name in enumerate(rows[0]) if not name.startswith("Time/")]
w = csv.writer(sys.stdout, lineterminator="\n")
for r in rows:
    w.writerow([r[i] for i in keep])' "$1"
}

run() {  # NAME ARGS...: one run, compared with (or recorded as) the fixture NAME
  local name=$1
  shift
  if ! "$mice" train "$@" --env SafetyHopperVelocity-v1 --steps 40000 --seed 7 \
      steps_per_epoch=10000 --out "$work/$name" >"$work/$name.log" 2>&1; then
    echo "FAIL: $name did not run"; tail -5 "$work/$name.log"; failures=$((failures + 1)); return
  fi
  strip_time "$work/$name/progress.csv" >"$work/$name.progress.csv"
  # Hashed without its checksum member (added after the fixtures were recorded; it is a
  # function of the rest).
  sed 's/,"checksum":"fnv1a64:[0-9a-f]*"//' "$work/$name/checkpoints/latest.json" |
    sha256sum | cut -d' ' -f1 >"$work/$name.checkpoint.sha256"
  if [ "$record" = "--record" ]; then
    cp "$work/$name.progress.csv" "$work/$name.checkpoint.sha256" "$fixtures/"
    echo "recorded: $name"
  elif cmp -s "$work/$name.progress.csv" "$fixtures/$name.progress.csv" &&
       cmp -s "$work/$name.checkpoint.sha256" "$fixtures/$name.checkpoint.sha256"; then
    echo "ok: $name bit-identical"
  else
    echo "FAIL: $name differs from its fixture"
    diff "$fixtures/$name.progress.csv" "$work/$name.progress.csv" | head -4
    failures=$((failures + 1))
  fi
}

run cpo --algo cpo
run pidlag --algo pidlag
run mice-cpo-release --algo mice-cpo mice.variant=release
run mice-cpo-paper --algo mice-cpo mice.variant=paper
run mice-pidlag --algo mice-pidlag
run mice-cpo-authors --algo mice-cpo --preset mice-authors num_envs=2
finish
