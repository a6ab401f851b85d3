#!/usr/bin/env bash
# bound_cli.sh MICE: `mice bound` on the gridworld and a garnet with policies from
# `mice cmdp optimum`, a uniform policy and a CPO step; exit statuses (0 within the
# bounds, 2 bad input, nothing written).
set -u
mice=$1
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "${here%/tests/*}/tests/expect.sh"  # $work (removed at exit), failures=0, expect, finish

# policy FILE S A ROW: a policy file with the same row (A comma-separated numbers) in all S states.
policy() {
  local rows="" s
  for ((s = 0; s < $2; s++)); do rows+="${rows:+,}[$4]"; done
  echo "{\"format\": \"mice-policy\", \"version\": 1, \"states\": $2, \"actions\": $3, \"probabilities\": [$rows]}" >"$1"
}

# The gridworld (35 states, 4 actions) with a threshold a step from uniform can reach.
expect 0 "wrote" "$mice" cmdp generate gridworld --threshold 3 -o "$work/grid.json"
policy "$work/uniform.json" 35 4 "0.25,0.25,0.25,0.25"
all_forms="cpo_tv.*cpo_kl.*cpo_bound.*eq15.*eq58.*proof_supported"
expect 0 "$all_forms" bash -c "'$mice' bound '$work/grid.json' --from '$work/uniform.json' --cpo-step --step-out '$work/step.json' | tr '\n' ' '"
expect 0 "TV mean.*eps_C.*I \(eq. 61\).*feasible: CPO, problem 9 +yes, yes" bash -c "'$mice' bound '$work/grid.json' --from '$work/uniform.json' --to '$work/step.json' | tr '\n' ' '"
# The written step read back gives the same report.
"$mice" bound "$work/grid.json" --from "$work/uniform.json" --cpo-step --json |
  sed '/"problem9": {/,/}/d; /"cpo_step"/d' >"$work/a.json"
"$mice" bound "$work/grid.json" --from "$work/uniform.json" --to "$work/step.json" --json >"$work/b.json"
same "$work/a.json" "$work/b.json"
# A step that solved problem 9 carries its certificate.
expect 0 '"duality_gap"' "$mice" bound "$work/grid.json" --from "$work/uniform.json" --cpo-step --json
# With c^I: MICE-CPO's step, I > 0 in the report.
rows=""; for ((s = 0; s < 35; s++)); do rows+="${rows:+,}[0.01,0.01,0.01,0.01]"; done
echo "{\"intrinsic\": [$rows]}" >"$work/ci.json"
expect 0 '"I_proof": 0\.[0-9]' "$mice" bound "$work/grid.json" --from "$work/uniform.json" --cpo-step --intrinsic "$work/ci.json" --json
# c^I from the MICE cost model on episodes of pi_k; the same seed gives the same report.
expect 0 '"I_proof": 0\.[0-9]' "$mice" bound "$work/grid.json" --from "$work/uniform.json" --cpo-step --cost h=0.6 --episodes 100 --seed 3 --json
"$mice" bound "$work/grid.json" --from "$work/uniform.json" --cpo-step --cost h=0.6 --seed 3 --json >"$work/c1.json"
"$mice" bound "$work/grid.json" --from "$work/uniform.json" --cpo-step --cost h=0.6 --seed 3 --json >"$work/c2.json"
same "$work/c1.json" "$work/c2.json"
# Two policies from `mice cmdp optimum` (thresholds 3 and 2) and the optimum's own CPO step.
expect 0 "policy_file" "$mice" cmdp optimum "$work/grid.json" --policy-out "$work/opt3.json"
expect 0 "wrote" "$mice" cmdp generate gridworld --threshold 2 -o "$work/grid2.json"
expect 0 "policy_file" "$mice" cmdp optimum "$work/grid2.json" --policy-out "$work/opt2.json"
expect 0 "$all_forms" bash -c "'$mice' bound '$work/grid.json' --from '$work/opt3.json' --to '$work/opt2.json' | tr '\n' ' '"
# A garnet.
expect 0 "wrote" "$mice" cmdp generate garnet -S 12 -A 3 --seed 4 -o "$work/garnet.json"
expect 0 "policy_file" "$mice" cmdp optimum "$work/garnet.json" --policy-out "$work/gopt.json"
policy "$work/guniform.json" 12 3 "0.3,0.3,0.4"
expect 0 '"forms"' "$mice" bound "$work/garnet.json" --from "$work/guniform.json" --cpo-step --delta 0.05 --json
expect 0 "$all_forms" bash -c "'$mice' bound '$work/garnet.json' --from '$work/guniform.json' --to '$work/gopt.json' | tr '\n' ' '"

# Bad input: exit 2, one message naming the argument, no file written.
expect 2 "policy is for 35 states x 4 actions, the model has 12" "$mice" bound "$work/garnet.json" --from "$work/uniform.json" --cpo-step
policy "$work/bad_row.json" 35 4 "0.5,0.25,0.25,0.25"
expect 2 "bad_row.json.*probabilities" "$mice" bound "$work/grid.json" --from "$work/uniform.json" --to "$work/bad_row.json"
expect 2 "--delta: must be a positive number, got 0" "$mice" bound "$work/grid.json" --from "$work/uniform.json" --cpo-step --delta 0 --step-out "$work/x1.json"
no_file "$work/x1.json"
expect 2 "--delta: must be a positive number, got -1" "$mice" bound "$work/grid.json" --from "$work/uniform.json" --to "$work/step.json" --delta -1
expect 2 "--delta" "$mice" bound "$work/grid.json" --from "$work/uniform.json" --to "$work/step.json" --delta nan
expect 2 "exactly one of --to" "$mice" bound "$work/grid.json" --from "$work/uniform.json" --to "$work/step.json" --cpo-step
expect 2 "exactly one of --to" "$mice" bound "$work/grid.json" --from "$work/uniform.json"
expect 2 "--step-out: only with --cpo-step" "$mice" bound "$work/grid.json" --from "$work/uniform.json" --to "$work/step.json" --step-out "$work/x2.json"
no_file "$work/x2.json"
echo '{"intrinsic": [[0, 1]]}' >"$work/ci_shape.json"
expect 2 "ci_shape.json: intrinsic.*entries, expected 35" "$mice" bound "$work/grid.json" --from "$work/uniform.json" --cpo-step --intrinsic "$work/ci_shape.json"
rows=""; for ((s = 0; s < 35; s++)); do rows+="${rows:+,}[0,0,0,${s}e-3]"; done
echo "{\"intrinsic\": [$(echo "$rows" | sed 's/\[0,0,0,5e-3\]/[0,0,-1,0]/')]}" >"$work/ci_neg.json"
expect 2 "ci_neg.json: intrinsic\[5\]\[2\].*>= 0, got -1" "$mice" bound "$work/grid.json" --from "$work/uniform.json" --cpo-step --intrinsic "$work/ci_neg.json"
echo '{"c": 1}' >"$work/ci_field.json"
expect 2 "ci_field.json.*\"intrinsic\"" "$mice" bound "$work/grid.json" --from "$work/uniform.json" --cpo-step --intrinsic "$work/ci_field.json"
expect 2 "unknown key 'bogus' for the cost model" "$mice" bound "$work/grid.json" --from "$work/uniform.json" --cpo-step --cost bogus=1
expect 2 "--cost: give c\^I either" "$mice" bound "$work/grid.json" --from "$work/uniform.json" --cpo-step --cost h=0.6 --intrinsic "$work/ci.json"
expect 2 "--episodes: 0 is out of range" "$mice" bound "$work/grid.json" --from "$work/uniform.json" --cpo-step --cost h=0.6 --episodes 0
expect 2 "missing|cannot|No such" "$mice" bound "$work/nothere.json" --from "$work/uniform.json" --cpo-step
# Issue cases (a review's reproductions), each now exact:
# A. A CPO step from the constrained optimum of the chain model: staying put is optimal
#    (objective 0); the dual's tilted answer was 0.3 lower in J_R with a gap of 0.0139.
expect 0 "wrote" "$mice" cmdp generate chain -o "$work/chain.json"
expect 0 "policy_file" "$mice" cmdp optimum "$work/chain.json" --policy-out "$work/chain_opt.json"
"$mice" bound "$work/chain.json" --from "$work/chain_opt.json" --cpo-step --json >"$work/chainA.json"
check 'python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j[\"J_R_next\"] >= j[\"J_R_k\"] - 1e-9, j; assert j[\"problem9\"][\"duality_gap\"] <= 1e-8, j[\"problem9\"]" "$work/chainA.json"' \
  "A: the step from the optimum loses no reward and its gap is certified (<= 1e-8)"
# B. States the occupancy never visits, set uniform in the default gridworld's optimum:
#    mean KL 0 (it was NaN, 0 x inf), feasible.
expect 0 "wrote" "$mice" cmdp generate gridworld -o "$work/grid_default.json"
expect 0 "policy_file" "$mice" cmdp optimum "$work/grid_default.json" --policy-out "$work/gopt.json"
python3 - "$work/gopt.json" "$work/gopt_b.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
for s in (16, 17):
    p["probabilities"][s] = [0.25] * 4
json.dump(p, open(sys.argv[2], "w"))
PY
"$mice" bound "$work/grid_default.json" --from "$work/gopt.json" --to "$work/gopt_b.json" --json >"$work/B.json"; rc=$?
check '[ $rc -eq 0 ] && python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j[\"kl_mean\"] == 0.0, j[\"kl_mean\"]" "$work/B.json"' \
  "B: unvisited states add nothing to the mean KL (0, not NaN), exit 0"
# C. Rounding below zero: a near-identity KL is >= 0, so a tiny delta gives no NaN.
expect 0 "wrote" "$mice" cmdp generate garnet -S 50 -A 4 -b 5 --seed 1 -o "$work/g50.json"
policy "$work/u50.json" 50 4 "0.25,0.25,0.25,0.25"
expect 0 "cpo_kl" "$mice" bound "$work/g50.json" --from "$work/u50.json" --cpo-step --delta 1e-18
"$mice" bound "$work/g50.json" --from "$work/u50.json" --cpo-step --delta 1e-18 --json >"$work/C.json"
check '! grep -q "\"nan\"" "$work/C.json"' "C: no NaN in the report of a 1e-18 step"
# D. The same update, the same verdict as `mice prove --replay`: one tolerance rule.
D=${here%/tests/*}/proofs_check/corpus/theorem2-proof_supported-search_seed2-tightest
if [ -e "$D.json" ]; then
  expect 0 "holds" "$mice" prove --replay "$D.json"
  ci_of() { python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(json.dumps({'intrinsic': j['intrinsic']}))" "$1"; }
  ci_of "$D.json" >"$work/D_ci.json" 2>/dev/null
  delta=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['delta'])" "$D.json" 2>/dev/null)
  if [ -s "$work/D_ci.json" ] && [ -n "$delta" ]; then
    expect 0 "proof_supported" "$mice" bound "$D.model.json" --from "$D.pi.json" --to "$D.pi.json" \
      --intrinsic "$work/D_ci.json" --delta "$delta"
  fi
fi
# Minor: inf and NaN apart in JSON; a form whose premise fails says nothing ("holds": null).
#   An update far outside a tiny trust region: the problem-9 forms do not apply, and the
#   optimum leaves pi_k's support in visited states, so the max KL is infinite.
"$mice" bound "$work/grid.json" --from "$work/opt3.json" --to "$work/uniform.json" --delta 1e-6 --json >"$work/M.json"
check 'python3 -c "
import json, sys
j = json.load(open(sys.argv[1]))
off = [f for f in j[\"forms\"] if not f[\"applies\"]]
assert off and all(f[\"holds\"] is None for f in off), j[\"forms\"]
assert all(isinstance(f[\"holds\"], bool) for f in j[\"forms\"] if f[\"applies\"])
assert j[\"kl_max\"] == \"inf\", j[\"kl_max\"]
" "$work/M.json"' "a form whose premise fails has holds: null; an infinite KL is \"inf\", not null"
# Minor: a custom grid size keeps a hazard band (a model with a cost).
expect 0 "wrote" "$mice" cmdp generate gridworld --width 9 --height 4 -o "$work/g94.json"
check 'python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert any(any(v > 0 for v in row) for row in j[\"cost\"]), list(j)" "$work/g94.json"' \
  "gridworld --width/--height keeps the scaled hazard band"

finish
