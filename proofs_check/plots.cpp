#include "proofs_check/plots.hpp"

#include <filesystem>

#include "lib/error.hpp"
#include "lib/plot/plot.hpp"
#include "lib/table.hpp"

namespace mice::proofs {

namespace {

// Bins of the slack histograms: fine enough to show where the mass sits near zero.
constexpr int kSlackBins = 40;

// One histogram per variant with instances, named CHECK-VARIANT<suffix>.png.
void slack_histograms(const std::vector<VariantSummary>& summaries, const std::string& what,
                      const std::string& suffix, const std::filesystem::path& dir,
                      PlotReport& report) {
  for (const VariantSummary& s : summaries) {
    if (s.slacks.empty()) continue;
    const std::string name = s.check->name + "-" + s.info().name;
    const std::string path = (dir / (name + suffix + ".png")).string();
    const std::string title = "slack of " + s.check->name + " / " + s.info().name + ", " + what +
                              ": " + std::to_string(s.instances) + " instances, " +
                              std::to_string(s.failures) + " failures, min " +
                              fmt_g(s.min_slack, 4);
    plot::histogram(s.slacks, kSlackBins, title, path);
    report.written.push_back(path);
  }
}

// The points of one curve with t > 0 and error > 0 (log axes).
plot::Series log_series(const std::string& name, const std::vector<Index>& t,
                        const std::vector<double>& error) {
  plot::Series s;
  s.name = name;
  for (std::size_t k = 0; k < t.size() && k < error.size(); ++k)
    if (t[k] > 0 && error[k] > 0) {
      s.x.push_back(static_cast<double>(t[k]));
      s.y.push_back(error[k]);
    }
  return s;
}

}  // namespace

std::vector<Instance> theorem3_curve_instances(const SuiteOptions& options, Index count) {
  std::vector<Instance> out;
  for (Index i = 0; i < options.instances && static_cast<Index>(out.size()) < count; ++i) {
    Instance x = random_instance(options.seed, static_cast<std::uint64_t>(i), options.random);
    if (theorem3_runs_on(x)) out.push_back(std::move(x));
  }
  return out;
}

PlotReport write_plots(const std::vector<VariantSummary>& random,
                       const std::vector<VariantSummary>& searched,
                       const std::vector<Instance>& curve_instances, const std::string& dir) {
  namespace fs = std::filesystem;
  PlotReport report;
  if (!plot::gnuplot_available()) {
    report.note = "gnuplot not found: no plots written";
    return report;
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir, "cannot create folder: " + ec.message());
  slack_histograms(random, "random and built-in", "-slack", dir, report);
  slack_histograms(searched, "adversarial search", "-search-slack", dir, report);

  // theorem3: one decaying and one control curve per instance.
  if (curve_instances.empty()) return report;
  std::vector<plot::Series> decaying, control;
  for (const Instance& x : curve_instances) {
    const Theorem3Curves c = theorem3_curves(x);
    decaying.push_back(log_series(x.id + " (rate " + fmt_g(c.rate, 3) + ")", c.t, c.decaying));
    control.push_back(log_series(x.id, c.t, c.control));
  }
  plot::LinePlotAxes axes;
  axes.x_label = "updates t";
  axes.y_label = "||Q_t - Q*_C||_inf";
  axes.log_x = axes.log_y = true;
  const std::string curves = (fs::path(dir) / "theorem3-error-curves.png").string();
  plot::line_plot(decaying, axes, "theorem3: c^I = h 0.99^k g, error to Q*_C", curves);
  report.written.push_back(curves);
  const std::string controls = (fs::path(dir) / "theorem3-control-curves.png").string();
  plot::line_plot(control, axes, "theorem3 control: gamma_I = 1, error to Q*_C", controls);
  report.written.push_back(controls);
  return report;
}

}  // namespace mice::proofs
