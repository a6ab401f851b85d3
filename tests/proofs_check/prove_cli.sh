#!/usr/bin/env bash
# prove_cli.sh MICE CORPUS: exit statuses of `mice prove` (0 ok, 1 expected statement
# failed or replay disagrees, 2 bad input).
set -u
mice=$1
corpus=$2

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "${here%/tests/*}/tests/expect.sh"  # $work (removed at exit), failures=0, expect, finish

# One short run with a 2 s adversarial search: the table with its own columns, the JSON
# counts, replayable random and searched cases, and the plots.
expect 0 "theorem1 +cpo_supported" "$mice" prove --instances 20 --builtin 0 --search 2 --json "$work/p.json" --out "$work/out"
expect 0 '"min_slack"' cat "$work/p.json"
expect 0 '"searched"' cat "$work/p.json"
expect 0 '"search_excluded"' cat "$work/p.json"
expect 0 "same_verdict +true" "$mice" prove --replay "$work/out/lemma1-printed-tightest.json"
expect 0 "same_verdict +true" "$mice" prove --replay "$work/out/lemma2-proof_form-tightest.json"
expect 0 "same_verdict +true" "$mice" prove --replay "$work/out/theorem3-sampled-tightest.json"
expect 0 "same_verdict +true" "$mice" prove --replay "$work/out/theorem2-eq58-search-tightest.json"
expect 0 "same_verdict +true" "$mice" prove --replay "$work/out/lemma1-printed-search-tightest.json"
if command -v gnuplot >/dev/null; then
  expect 0 "theorem1-printed-search-slack.png" ls "$work/out"
  expect 0 "theorem3-error-curves.png" ls "$work/out"
fi
expect 2 "--search: must not be negative" "$mice" prove --search -1
expect 2 "unknown check 'nope'" "$mice" prove --checks pdl,nope
expect 2 "--instances: -?[0-9]+ is out of range \[1, " "$mice" prove --instances 0
expect 2 "--instances: -?[0-9]+ is out of range \[1, " "$mice" prove --instances -3
echo '{"format": "mice-proof-instance", ' > "$work/bad.json"
expect 2 "bad.json" "$mice" prove --replay "$work/bad.json"
expect 2 "missing.json" "$mice" prove --replay "$work/missing.json"
for f in "$corpus"/*-failure.json; do
  expect 0 "recorded_verdict +fails" "$mice" prove --replay "$f"
done

# A replay descriptor follows the rules of any input: a negative tolerance, a negative
# c^I or an empty file name exit 2 naming the field; a recorded side that the replay does
# not reach exits 1.
bad_case() {  # NAME PYTHON-EDIT: a copy of a corpus case with one field edited
  cp "$corpus"/pdl-printed-tightest*.json "$work/"
  python3 -c "
import json, sys
d = json.load(open(sys.argv[1]))
$2
json.dump(d, open(sys.argv[2], 'w'))" "$work/pdl-printed-tightest.json" "$work/$1.json"
}
bad_case tol 'd["tolerance"] = -1'
expect 2 "tol.json.tolerance: must be a finite number >= 0" "$mice" prove --replay "$work/tol.json"
bad_case ci 'd["intrinsic"][0][0] = -0.5'
expect 2 "ci.json.intrinsic: must not be negative" "$mice" prove --replay "$work/ci.json"
bad_case noname 'd["model"] = ""'
expect 2 "noname.json.model: is empty" "$mice" prove --replay "$work/noname.json"
bad_case lhs 'd["lhs"] = d["lhs"] + 1.0; d["rhs"] = d["rhs"] + 1.0'
expect 1 "same_value +false" "$mice" prove --replay "$work/lhs.json"

# Certificates: a failure of eq. 15 and of eq. 72 certified in exact arithmetic; a run's
# saved cases carry theirs; a case whose statistic is a learning run has none (exit 2);
# --certify without FILE needs --out; --rewrite stores the certificate in a copy.
expect 0 "certified +certified fails" "$mice" prove --certify "$corpus/theorem2-eq15-failure.json"
expect 0 '"certified": "certified fails"' "$mice" prove --certify "$corpus/ci_bounds-printed-failure.json" --print-json
expect 0 "theorem1" "$mice" prove --instances 10 --builtin 0 --checks ci_bounds,theorem1 --certify --out "$work/cert"
expect 0 '"certificate"' cat "$work/cert/ci_bounds-printed-tightest.json"
expect 0 "certified +certified holds" "$mice" prove --certify "$work/cert/theorem1-printed-tightest.json"
expect 2 "--certify: lemma2 sampled is a statistic of a learning run" "$mice" prove --certify "$corpus/lemma2-sampled-failure.json"
expect 2 "--certify: needs FILE, or --out" "$mice" prove --instances 5 --certify
expect 2 "missing.json" "$mice" prove --certify "$work/missing.json"
cp "$corpus"/theorem3-literal-failure*.json "$work/"
expect 0 "rewritten" "$mice" prove --certify "$work/theorem3-literal-failure.json" --rewrite
expect 0 '"verdict": "certified fails"' cat "$work/theorem3-literal-failure.json"
finish
