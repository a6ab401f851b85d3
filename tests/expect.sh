# expect.sh: shared helpers of the shell tests of the mice command line (sourced).
# Sourcing it sets up what every such test needs: `work`, a fresh folder removed at exit
# (a test that needs more at exit sets its own trap after sourcing), and the counter
# `failures` at 0, which the helpers raise; a test ends with `finish`.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0

# finish: print the number of failures; exit 0 when there were none, 1 otherwise.
finish() {
  echo "$failures failure(s)"
  [ "$failures" -eq 0 ] || exit 1
  exit 0
}

# expect STATUS PATTERN CMD...: run CMD, require exit STATUS and PATTERN in its output.
expect() {
  local status=$1 pattern=$2
  shift 2
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  if [ "$rc" -ne "$status" ]; then
    echo "FAIL: '$*' exited $rc, expected $status"; echo "$out" | head -5; failures=$((failures + 1))
  elif ! grep -qE -- "$pattern" <<<"$out"; then
    echo "FAIL: '$*' output lacks /$pattern/"; echo "$out" | head -5; failures=$((failures + 1))
  else
    echo "ok: $* -> $rc"
  fi
}

# no_file PATH: a failed command must not have written PATH.
no_file() {
  if [ -e "$1" ]; then echo "FAIL: $1 was written"; failures=$((failures + 1)); fi
}

# strip_time FILE: a progress.csv without the wall-clock Time/* columns.
strip_time() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) keep[i] = ($i !~ /^Time\//) }
           { line = ""; for (i = 1; i <= NF; i++) if (keep[i]) line = line $i ","; print line }' "$1"
}

# check CONDITION TEXT: evaluate a shell condition; count a failure when it is false.
check() {
  if eval "$1"; then echo "ok: $2"; else echo "FAIL: $2"; failures=$((failures + 1)); fi
}

# strip_cols FILE REGEX: a CSV without the columns whose header matches REGEX.
strip_cols() {
  awk -F, -v re="$2" 'NR == 1 { for (i = 1; i <= NF; i++) keep[i] = ($i !~ re) }
           { line = ""; for (i = 1; i <= NF; i++) if (keep[i]) line = line $i ","; print line }' "$1"
}

# same A B: files A and B must be identical.
same() {
  if cmp -s "$1" "$2"; then echo "ok: $1 == $2"; else echo "FAIL: $1 != $2"; failures=$((failures + 1)); fi
}
