// mice_plot: every function writes a real PNG; gnuplot failures leave no file; the data
// lines handed to gnuplot are exact.
#include <unistd.h>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "lib/error.hpp"
#include "lib/plot/plot.hpp"
#include "tests/plot/png_check.hpp"

namespace fs = std::filesystem;
using namespace mice;
using namespace mice::plot;

namespace {
fs::path scratch(const std::string& name) { return testing::scratch_dir("mice-test-plot", name); }
using testing::entries;
using testing::is_png;
}  // namespace

TEST_CASE("heatmap writes a PNG, with and without labels", "[plot]") {
  REQUIRE_GNUPLOT();
  const fs::path dir = scratch("heatmap");
  RowMat v(3, 4);
  for (Index y = 0; y < 3; ++y)
    for (Index x = 0; x < 4; ++x) v(y, x) = std::sin(double(x + 2 * y));
  heatmap(v, "plain", (dir / "plain.png").string());
  std::vector<std::string> labels(12, "\u2191");
  labels[5] = "\u2192";
  heatmap(v, "labels", (dir / "labels.png").string(), labels);
  CHECK(is_png(dir / "plain.png", 2000));
  CHECK(is_png(dir / "labels.png", 2000));
  // Labels add ink: the labelled picture differs from the plain one.
  CHECK(fs::file_size(dir / "plain.png") != fs::file_size(dir / "labels.png"));
  CHECK(entries(dir) == 2);
  fs::remove_all(dir);
}

TEST_CASE("heatmap accepts a constant grid and rejects bad input", "[plot]") {
  REQUIRE_GNUPLOT();
  const fs::path dir = scratch("heatmap-bad");
  heatmap(RowMat::Constant(2, 2, 1.5), "constant", (dir / "c.png").string());
  CHECK(is_png(dir / "c.png", 1000));
  CHECK_THROWS_AS(heatmap(RowMat::Zero(2, 2), "t", (dir / "x.png").string(), {"a"}), InputError);
  RowMat bad = RowMat::Zero(2, 2);
  bad(1, 0) = std::nan("");
  CHECK_THROWS_AS(heatmap(bad, "t", (dir / "x.png").string()), InputError);
  CHECK(entries(dir) == 1);
  fs::remove_all(dir);
}

TEST_CASE("line_plot writes a PNG on linear and log axes", "[plot]") {
  REQUIRE_GNUPLOT();
  const fs::path dir = scratch("line");
  Series a{"squares", {}, {}, {}, {}}, b{"linear", {}, {}, {}, {}};
  for (int i = 1; i <= 100; ++i) {
    a.x.push_back(i);
    a.y.push_back(double(i) * i);
    b.x.push_back(i);
    b.y.push_back(i);
  }
  line_plot({a, b}, {"x", "y", false, false}, "linear", (dir / "lin.png").string());
  line_plot({a, b}, {"x", "y", true, true}, "log-log", (dir / "log.png").string());
  CHECK(is_png(dir / "lin.png", 2000));
  CHECK(is_png(dir / "log.png", 2000));
  Series zero{"zero", {0.0}, {1.0}, {}, {}};
  CHECK_THROWS_AS(line_plot({zero}, {"", "", true, false}, "t", (dir / "x.png").string()),
                  InputError);
  CHECK_THROWS_AS(
      line_plot({Series{"short", {1.0, 2.0}, {1.0}, {}, {}}}, {}, "t", (dir / "x.png").string()),
      InputError);
  CHECK(entries(dir) == 2);
  fs::remove_all(dir);
}

TEST_CASE("histogram counts match a hand count and the PNG is written", "[plot]") {
  // Bins of [0, 4] in 4: [0,1) [1,2) [2,3) [3,4]; 4.0 falls in the closed last bin.
  const std::vector<double> values = {0.0, 0.5, 1.0, 2.5, 2.9, 3.0, 4.0};
  CHECK(histogram_counts(values, 4) == std::vector<Index>{2, 1, 2, 2});
  CHECK(histogram_counts({7.0, 7.0}, 3) == std::vector<Index>{2, 0, 0});
  CHECK_THROWS_AS(histogram_counts(values, 0), InputError);
  CHECK_THROWS_AS(histogram_counts({}, 3), InputError);
  REQUIRE_GNUPLOT();
  const fs::path dir = scratch("hist");
  histogram(values, 4, "hist", (dir / "h.png").string());
  CHECK(is_png(dir / "h.png", 1000));
  fs::remove_all(dir);
}

TEST_CASE("a failing gnuplot gives InputError and leaves no file", "[plot]") {
  REQUIRE_GNUPLOT();
  const fs::path dir = scratch("fail");
  RowMat v = RowMat::Identity(2, 2);

  // gnuplot cannot open its output in a missing folder.
  const fs::path missing = dir / "no-such-folder" / "x.png";
  CHECK_THROWS_AS(heatmap(v, "t", missing.string()), InputError);
  CHECK_FALSE(fs::exists(missing.parent_path()));

  // A "gnuplot" that fails without drawing anything.
  PlotOptions failing;
  failing.gnuplot = "false";
  CHECK_THROWS_AS(heatmap(v, "t", (dir / "f.png").string(), {}, failing), InputError);
  CHECK_THROWS_AS(histogram({1.0, 2.0}, 2, "t", (dir / "h.png").string(), failing), InputError);
  CHECK(entries(dir) == 0);

  // A missing program is reported, not run.
  PlotOptions absent;
  absent.gnuplot = "mice-no-such-gnuplot";
  CHECK_FALSE(gnuplot_available(absent));
  CHECK_THROWS_WITH(
      line_plot({Series{"s", {1.0}, {1.0}, {}, {}}}, {}, "t", (dir / "l.png").string(), absent),
      Catch::Contains("not found"));
  CHECK(entries(dir) == 0);
  fs::remove_all(dir);
}

TEST_CASE("line_plot draws a shaded band and rejects a malformed one", "[plot]") {
  REQUIRE_GNUPLOT();
  const fs::path dir = scratch("band");
  Series s{"mean", {1, 2, 3}, {1, 4, 9}, {0, 3, 7}, {2, 5, 11}};
  line_plot({s}, {}, "band", (dir / "band.png").string());
  CHECK(is_png(dir / "band.png", 2000));
  Series short_band{"b", {1, 2}, {1, 2}, {0}, {2}};
  CHECK_THROWS_AS(line_plot({short_band}, {}, "t", (dir / "x.png").string()), InputError);
  Series inverted{"b", {1, 2}, {1, 2}, {0, 3}, {2, 2.5}};
  CHECK_THROWS_WITH(line_plot({inverted}, {}, "t", (dir / "x.png").string()),
                    Catch::Contains("y_low > y_high"));
  CHECK_FALSE(fs::exists(dir / "x.png"));
}

TEST_CASE("bar_chart_data writes one line per bar and rejects bad bars", "[plot]") {
  const std::string data =
      bar_chart_data({{"plain", -0.5, -0.75, -0.25}, {"e\"i", 0.125, 0.0, 0.25}});
  CHECK(data == "0 -0.5 -0.75 -0.25 \"plain\"\n1 0.125 0 0.25 \"e'i\"\n");
  CHECK_THROWS_AS(bar_chart_data({}), InputError);
  CHECK_THROWS_AS(bar_chart_data({{"low above", 1.0, 1.5, 2.0}}), InputError);
  CHECK_THROWS_AS(bar_chart_data({{"high below", 1.0, 0.0, 0.5}}), InputError);
  CHECK_THROWS_AS(bar_chart_data({{"nan", std::nan(""), 0.0, 1.0}}), InputError);
}

TEST_CASE("bar_chart and stacked_plot write PNGs and failures leave no file", "[plot]") {
  REQUIRE_GNUPLOT();
  const fs::path dir = scratch("bars");
  bar_chart({{"a", 1.0, 0.5, 1.5}, {"b", -2.0, -3.0, -1.0}}, "error", "bars",
            (dir / "bars.png").string());
  CHECK(is_png(dir / "bars.png", 2000));
  Panel top, bottom;
  top.series.resize(1);
  top.series[0].name = "up";
  top.series[0].x = {0, 1, 2};
  top.series[0].y = {1, 2, 3};
  top.references = {{"limit", 2.5}};
  bottom.series.resize(1);
  bottom.series[0].name = "down";
  bottom.series[0].x = {1, 10, 100};
  bottom.series[0].y = {3, 2, 1};
  bottom.axes.log_x = true;
  stacked_plot({top, bottom}, "panels", (dir / "stack.png").string());
  CHECK(is_png(dir / "stack.png", 2000));
  CHECK(entries(dir) == 2);

  // Bad input and a failing gnuplot: InputError and nothing new in the folder.
  bottom.references = {{"zero on log", 0.0}};
  bottom.axes.log_y = true;
  CHECK_THROWS_AS(stacked_plot({top, bottom}, "t", (dir / "x.png").string()), InputError);
  CHECK_THROWS_AS(stacked_plot({}, "t", (dir / "x.png").string()), InputError);
  PlotOptions failing;
  failing.gnuplot = "false";
  CHECK_THROWS_AS(bar_chart({{"a", 1.0, 0.5, 1.5}}, "y", "t", (dir / "f.png").string(), failing),
                  InputError);
  CHECK_THROWS_AS(stacked_plot({top}, "t", (dir / "g.png").string(), failing), InputError);
  CHECK(entries(dir) == 2);
  fs::remove_all(dir);
}
