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
finish
