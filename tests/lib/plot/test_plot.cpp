// mice_plot: every function writes a real PNG of the asked size and its CSV beside it;
// gnuplot failures leave neither; the CSV rows are exact; the recipes embedded in the
// library are plots/*.gp verbatim, and plots/README.md names only recipes that exist.
// Source: lib/plot/plot.cpp, lib/plot/recipes.hpp.
#include <unistd.h>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "lib/error.hpp"
#include "lib/plot/plot.hpp"
#include "lib/plot/recipes.hpp"
#include "tests/lib/plot/png_check.hpp"

namespace fs = std::filesystem;
using namespace mice;
using namespace mice::plot;

namespace {
fs::path scratch(const std::string& name) { return testing::scratch_dir("mice-test-plot", name); }
using testing::entries;
using testing::is_png;

// The whole text of a file.
std::string read(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The lines of a file that are neither empty nor comments.
std::vector<std::string> data_rows(const fs::path& path) {
  std::vector<std::string> rows;
  std::istringstream in(read(path));
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#') rows.push_back(line);
  return rows;
}

// Width and height from a PNG's IHDR chunk (big-endian at bytes 16 and 20).
std::pair<long, long> png_size(const fs::path& path) {
  const std::string b = read(path);
  REQUIRE(b.size() > 24);
  const auto be = [&](std::size_t at) {
    long v = 0;
    for (std::size_t k = 0; k < 4; ++k) v = v * 256 + static_cast<unsigned char>(b[at + k]);
    return v;
  };
  return {be(16), be(20)};
}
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
  CHECK(entries(dir) == 4);  // two PNGs and their CSVs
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
  CHECK_THROWS_AS(
      heatmap(RowMat::Zero(2, 2), "t", (dir / "x.png").string(), {}, GridMarks{{4}, {}, {}}),
      InputError);  // a hazard outside the 2 x 2 grid
  CHECK(entries(dir) == 2);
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
  CHECK(entries(dir) == 4);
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
  // One row per bin, at its centre: [0, 4] in 4 bins of width 1.
  CHECK(data_rows(dir / "h.csv") == std::vector<std::string>{"0.5,2", "1.5,1", "2.5,2", "3.5,2"});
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
  CHECK_THROWS_AS(heatmap(v, "t", (dir / "f.png").string(), {}, {}, failing), InputError);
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

TEST_CASE("a truncated picture (gnuplot's short write on a full disk) is refused", "[plot]") {
  // gnuplot exits 0 after a short write; this stand-in draws with the real gnuplot and
  // then cuts its output to 4096 bytes, as a full disk does.
  REQUIRE_GNUPLOT();
  const fs::path dir = scratch("truncated");
  const fs::path fake = dir / "short-gnuplot";
  {
    std::ofstream out(fake);
    out << "#!/bin/sh\nscript=$(cat)\nprintf '%s\\n' \"$script\" | gnuplot || exit $?\n"
           "out=$(printf '%s\\n' \"$script\" | sed -n \"s/^out = '\\(.*\\)'$/\\1/p\" | head -n 1)\n"
           "truncate -s 4096 \"$out\"\n";
  }
  fs::permissions(fake, fs::perms::owner_all);
  PlotOptions cut;
  cut.gnuplot = fake.string();
  CHECK_THROWS_WITH(heatmap(RowMat::Identity(8, 8), "t", (dir / "h.png").string(), {}, {}, cut),
                    Catch::Contains("truncated (no IEND chunk"));
  CHECK(entries(dir) == 1);  // only the stand-in: no picture, no data, no temporary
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
  CHECK(data == "0,-0.5,-0.75,-0.25,\"plain\"\n1,0.125,0,0.25,\"e'i\"\n");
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
  CHECK(entries(dir) == 4);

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
  CHECK(entries(dir) == 4);
  fs::remove_all(dir);
}

TEST_CASE("heatmap's CSV has one row per cell with its label and marks", "[plot]") {
  REQUIRE_GNUPLOT();
  const fs::path dir = scratch("heatmap-csv");
  RowMat v(2, 3);
  v << 0, 1, 2, 3, 4, 5;  // v(y, x)
  std::vector<std::string> labels = {"a", "b", "c", "d", "e", "f"};
  GridMarks marks;
  marks.hazards = {1, 4};
  marks.starts = {0};
  marks.goals = {2, 4};  // a cell may carry two marks
  PlotOptions small;
  small.width_px = 640;
  small.height_px = 480;
  heatmap(v, "marks", (dir / "m.png").string(), labels, marks, small);
  CHECK(png_size(dir / "m.png") == std::pair<long, long>{640, 480});
  CHECK(data_file((dir / "m.png").string()) == (dir / "m.csv").string());
  CHECK(data_rows(dir / "m.csv") ==
        std::vector<std::string>{"0,0,0,\"a\",\"start\"", "1,0,1,\"b\",\"hazard\"",
                                 "2,0,2,\"c\",\"goal\"", "0,1,3,\"d\",\"\"",
                                 "1,1,4,\"e\",\"hazard goal\"", "2,1,5,\"f\",\"\""});
  fs::remove_all(dir);
}

TEST_CASE("stacked_plot's CSV holds one block of x,y,low,high per series", "[plot]") {
  REQUIRE_GNUPLOT();
  const fs::path dir = scratch("curves-csv");
  Panel top, bottom;
  top.series = {Series{"band", {0, 1}, {1, 2}, {0.5, 1.5}, {1.5, 2.5}},
                Series{"plain", {0, 1}, {3, 4}, {}, {}}};
  top.references = {{"limit", 2.5}};
  bottom.series = {Series{"other", {1, 10, 100}, {3, 2, 1}, {}, {}}};
  bottom.axes.log_x = true;
  stacked_plot({top, bottom}, "panels", (dir / "s.png").string());
  CHECK(is_png(dir / "s.png", 2000));
  // Three blocks (two blank lines between), each named in a comment line.
  const std::string text = read(dir / "s.csv");
  CHECK(text ==
        "# band\n0,1,0.5,1.5\n1,2,1.5,2.5\n\n\n# plain\n0,3,3,3\n1,4,4,4\n\n\n"
        "# other\n1,3,3,3\n10,2,2,2\n100,1,1,1\n");
  fs::remove_all(dir);
}

TEST_CASE("scene_plot writes its shapes as CSV blocks and rejects a bad colour", "[plot]") {
  REQUIRE_GNUPLOT();
  const fs::path dir = scratch("scene");
  Scene scene;
  scene.rects.push_back({-1, -1, 1, 1, "#969696", 1.0, true});
  scene.circles.push_back({0.5, 0.5, 0.2, "#2b8cbe", 0.5, false});
  scene.arrows.push_back({0, 0, 0.3, 0.3, "#000000"});
  scene.keys.push_back({"hazard", "#2b8cbe"});
  scene_plot(scene, "scene", (dir / "s.png").string());
  CHECK(is_png(dir / "s.png", 2000));
  // Colours as 0xAARRGGBB: the outline opaque, the circle half transparent (AA = 0x80).
  CHECK(data_rows(dir / "s.csv") ==
        std::vector<std::string>{
            "-1,-1,1,1," + std::to_string(0x969696L) + ",1",
            "0.5,0.5,0.20000000000000001," + std::to_string((0x80L << 24) | 0x2b8cbeL) + ",0",
            "0,0,0.29999999999999999,0.29999999999999999,0"});
  scene.circles[0].colour = "blue";
  CHECK_THROWS_WITH(scene_plot(scene, "t", (dir / "x.png").string()), Catch::Contains("#rrggbb"));
  CHECK(entries(dir) == 2);
  fs::remove_all(dir);
}

TEST_CASE("the embedded recipes are plots/*.gp verbatim", "[plot]") {
  const fs::path plots = fs::path(MICE_SOURCE_DIR) / "plots";
  std::set<std::string> on_disk, embedded;
  for (const auto& entry : fs::directory_iterator(plots))
    if (entry.path().extension() == ".gp") on_disk.insert(entry.path().stem().string());
  for (const Recipe& r : recipes()) {
    embedded.insert(std::string(r.name));
    CHECK(std::string(r.text) == read(plots / (std::string(r.name) + ".gp")));
  }
  CHECK(embedded == on_disk);
  for (const char* name : {"common", "curves", "heatmap", "bars", "histogram", "scene"})
    CHECK(embedded.count(name) == 1);
  CHECK_THROWS_AS(recipe("no-such-recipe"), InputError);
}

TEST_CASE("plots/README.md names existing recipes and every figure of docs/img", "[plot]") {
  const fs::path root(MICE_SOURCE_DIR);
  const std::string readme = read(root / "plots" / "README.md");
  const std::string redraw = read(root / "plots" / "redraw.sh");
  // Every `name.gp` the README mentions is a file of plots/.
  const std::regex gp("([a-z_]+)\\.gp");
  int named = 0;
  for (auto it = std::sregex_iterator(readme.begin(), readme.end(), gp);
       it != std::sregex_iterator(); ++it, ++named)
    CHECK(fs::exists(root / "plots" / ((*it)[1].str() + ".gp")));
  CHECK(named >= 6);
  // Every picture of docs/img has a row in the README and a `draw` line in redraw.sh.
  int figures = 0;
  for (const auto& entry : fs::directory_iterator(root / "docs" / "img")) {
    if (entry.path().extension() != ".png") continue;
    ++figures;
    const std::string stem = entry.path().stem().string();
    CHECK(readme.find("docs/img/" + stem + ".png") != std::string::npos);
    CHECK(redraw.find("draw " + stem + " ") != std::string::npos);
  }
  CHECK(figures >= 8);
  // The paper's figures 2 to 6 each have a row.
  for (int f = 2; f <= 6; ++f)
    CHECK(readme.find("| figure " + std::to_string(f) + " |") != std::string::npos);
}

TEST_CASE("a recipe run by hand on the written CSV draws the same picture", "[plot]") {
  REQUIRE_GNUPLOT();
  const fs::path dir = scratch("by-hand");
  const std::vector<Bar> bars = {{"a", 1.0, 0.5, 1.5}, {"b", -2.0, -3.0, -1.0}};
  bar_chart(bars, "error", "bars", (dir / "lib.png").string());
  // `gnuplot -e "..." plots/common.gp plots/bars.gp`, as plots/README.md documents.
  const fs::path plots = fs::path(MICE_SOURCE_DIR) / "plots";
  const std::string command = "cd '" + plots.parent_path().string() + "' && gnuplot -e \"data='" +
                              (dir / "lib.csv").string() + "'; out='" +
                              (dir / "hand.png").string() +
                              "'; title='bars'; ylabel='error'\" plots/common.gp plots/bars.gp";
  REQUIRE(std::system(command.c_str()) == 0);
  CHECK(png_size(dir / "hand.png") == std::pair<long, long>{800, 600});
  CHECK(read(dir / "hand.png") == read(dir / "lib.png"));
  fs::remove_all(dir);
}
