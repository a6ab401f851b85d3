#!/usr/bin/env bash
# redraw.sh MICE [OUT]: redraws every figure of docs/img from the committed run data in
# docs/results/runs with `mice plot` (recipe plots/curves.gp); each PNG gets its data
# beside it (.csv). Run from the repository root; `make plots` runs it with OUT =
# docs/img. plots/README.md says which figure is which.
set -euo pipefail
mice=$1
out=${2:-docs/img}
R=docs/results/runs
M=$R/hopper_1e6
H=SafetyHopperVelocity-v1
mkdir -p "$out"

# draw NAME RUN...: `mice plot RUN... -o OUT/NAME.png`, its summary table discarded.
draw() {
  local name=$1
  shift
  echo "plots: $out/$name.png"
  "$mice" plot "$@" -o "$out/$name.png" > /dev/null
}

# Project figure: CPO's cost scale and OmniSafe's dual on Hopper, seed 0.
draw hopper_cpo_cost_scale $M/cpo_${H}_s0 "$M/cpo_${H}_s0_cpo_cost_scale=per_step" \
  "$M/cpo_${H}_s0_cpo_dual=omnisafe_cpo_projection=torch_clamp"

# The paper's figure 4 layout (return row, cost row with the limit) with the estimation
# error of figures 2 and 5 as a third row, over seeds.
draw hopper_1e7_cpo_seeds $R/hopper_1e7/cpo_* $R/hopper_1e7/mice-cpo_*
draw hopper_1e7_pidlag_seeds $R/hopper_1e7/pidlag_* $R/hopper_1e7/mice-pidlag_*
draw walker2d_1e7_seeds $R/walker_1e7/cpo_* $R/walker_1e7/pidlag_*
draw walker2d_1e7_cpo_seeds $R/walker_1e7/cpo_* $R/walker_1e7/mice-cpo_*
draw walker2d_1e7_pidlag_seeds $R/walker_1e7/pidlag_* $R/walker_1e7/mice-pidlag_*
draw halfcheetah_1e7_seeds $R/halfcheetah_1e7/cpo_* $R/halfcheetah_1e7/pidlag_*
draw halfcheetah_1e7_cpo_seeds $R/halfcheetah_1e7/cpo_* $R/halfcheetah_1e7/mice-cpo_*
draw halfcheetah_1e7_pidlag_seeds $R/halfcheetah_1e7/pidlag_* $R/halfcheetah_1e7/mice-pidlag_*
draw pointgoal1_2e6 $R/pointgoal1_2e6/*/
draw pointgoal1_1e7 $R/pointgoal1_1e7/*/
draw mice_hopper_1e6 $M/cpo_${H}_s{0,5,10} $M/pidlag_${H}_s{0,5,10} $M/mice-cpo_*variant=* \
  $M/mice-pidlag_*variant=*

# The paper's figure 6: MICE-CPO's readings of eq. 3 and the constant ablation.
draw mice_cpo_ablations_1e6 $M/cpo_${H}_s0 "$M/cpo_${H}_s0_td3_cost_critic=true" \
  "$M/mice-cpo_${H}_s0_mice.variant=paper" "$M/mice-cpo_${H}_s0_mice.variant=release" \
  $M/mice-cpo_${H}_s0_mice.aggregate=mean $M/mice-cpo_${H}_s0_mice.empty_memory=zero \
  $M/mice-cpo_${H}_s0_mice.constant=*

# c^I by step within the episode, last epoch: eq. 3 as printed, the release variant and
# the proximity reading (docs/deep.md "What each variant's effect measures").
draw mice_readings_by_step --by-step "$M/mice-cpo_${H}_s0_mice.variant=paper" \
  "$M/mice-cpo_${H}_s0_mice.variant=release" "$M/mice-cpo_${H}_s0_mice.reading=proximity"
