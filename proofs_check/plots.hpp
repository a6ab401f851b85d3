// PNG pictures of a proof run (lib/plot, gnuplot): slack histograms and theorem3's
// error curves.
#pragma once

#include <string>
#include <vector>

#include "proofs_check/suite.hpp"

namespace mice::proofs {

/// What write_plots did: the pictures written, or why none were.
struct PlotReport {
  std::vector<std::string> written;  ///< paths of the PNG files
  std::string note;                  ///< non-empty when plotting was skipped (no gnuplot)
};

/// The first `count` instances of the random stream of `options` (among its
/// options.instances) on which theorem3 runs: the instances of its error curves.
std::vector<Instance> theorem3_curve_instances(const SuiteOptions& options, Index count);

/// Writes into `dir`: DIR/CHECK-VARIANT-slack.png, the histogram of every slack of each
/// variant of `random` that saw instances, the same as CHECK-VARIANT-search-slack.png for
/// `searched` (may be empty), and, when `curve_instances` is not empty,
/// theorem3-error-curves.png (||Q_t - Q*_C||_inf against t on log axes, one curve per
/// instance) and theorem3-control-curves.png (the same for the gamma_I = 1 control).
/// Without gnuplot nothing is written and the note says so.
PlotReport write_plots(const std::vector<VariantSummary>& random,
                       const std::vector<VariantSummary>& searched,
                       const std::vector<Instance>& curve_instances, const std::string& dir);

}  // namespace mice::proofs
