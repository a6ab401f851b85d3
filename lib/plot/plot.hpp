// PNG pictures drawn by gnuplot: heatmaps of grid values, line plots, histograms,
// stacked panels, bar charts with intervals and top-down scenes.
// Each function writes its data as CSV next to the picture (data_file(path)), sends the
// recipe's variables and the recipe of plots/*.gp (embedded, lib/plot/recipes.hpp) to
// gnuplot through gnuplot-iostream, and renames the finished picture and data onto their
// names, so a failed run leaves neither.
#pragma once

#include <string>
#include <vector>

#include "lib/types.hpp"

namespace mice::plot {

/// How gnuplot is run and how big the picture is.
struct PlotOptions {
  std::string gnuplot = "gnuplot";  ///< program name (searched on PATH) or path; Debian's default
  int width_px = 800;               ///< picture width in pixels (a readable single-figure size)
  int height_px = 600;              ///< picture height in pixels (4:3, gnuplot's own aspect)
  /// Where line plots put the legend (gnuplot `set key` arguments): beside the plot by
  /// default; "below" suits long curve names.
  std::string key = "outside right top";
};

/// True when `options.gnuplot` names an executable file (directly or on PATH).
bool gnuplot_available(const PlotOptions& options = {});

/// The CSV file a picture's data goes to: `picture` with the extension ".csv"
/// ("runs/demo/cost.png" -> "runs/demo/cost.csv").
std::string data_file(const std::string& picture);

/// The teaching marks of a grid picture, cells as indices y * W + x.
struct GridMarks {
  std::vector<Index> hazards;  ///< hatched cells (a cost is paid there)
  std::vector<Index> starts;   ///< cells marked S
  std::vector<Index> goals;    ///< cells marked G
};

/// Heatmap of a W x H grid (plots/heatmap.gp): `values` has H rows and W columns,
/// values(y, x) is cell (x, y), drawn with y = 0 at the bottom (as `mice demo` prints its
/// grid). `labels`, when not empty, holds W * H strings (index y * W + x; UTF-8 arrows
/// work) written in the middle of the cells; `marks` hatches the hazard cells and writes
/// S and G in the corner of the start and goal cells. The CSV has one row per cell:
/// x,y,value,label,marks (marks: space-separated "hazard", "start", "goal").
/// Throws InputError on bad sizes, a mark outside the grid or non-finite values, or when
/// gnuplot is missing or fails.
void heatmap(const RowMat& values, const std::string& title, const std::string& path,
             const std::vector<std::string>& labels = {}, const GridMarks& marks = {},
             const PlotOptions& options = {});

/// One named curve of a line plot: points (x[k], y[k]).
struct Series {
  std::string name;       ///< legend entry
  std::vector<double> x;  ///< abscissae
  std::vector<double> y;  ///< ordinates, same length as x
  /// Optional band drawn shaded behind the curve (e.g. mean +- std): both empty, or
  /// both as long as y with y_low[k] <= y_high[k].
  std::vector<double> y_low, y_high;
};

/// Axis labels and scales of a line plot.
struct LinePlotAxes {
  std::string x_label;  ///< text under the x axis (none by default)
  std::string y_label;  ///< text beside the y axis (none by default)
  bool log_x = false;   ///< logarithmic x axis (every x must then be > 0)
  bool log_y = false;   ///< logarithmic y axis (every y must then be > 0)
};

/// Line plot of one or more series (plots/curves.gp with one panel: lines, with points
/// on curves of at most 50, one legend entry each). The CSV holds one block per series,
/// rows x,y,low,high (low = high = y without a band). Throws InputError on empty or mismatched
/// series, non-finite values, non-positive values on a log axis, or when gnuplot is missing or
/// fails.
void line_plot(const std::vector<Series>& series, const LinePlotAxes& axes,
               const std::string& title, const std::string& path, const PlotOptions& options = {});

/// Counts of `values` in `bins` equal-width bins spanning [min, max] (the last bin is
/// closed on the right); a constant sample puts everything in bin 0. Throws InputError
/// when `bins` < 1, `values` is empty or holds a non-finite number.
std::vector<Index> histogram_counts(const std::vector<double>& values, int bins);

/// Histogram of `values` with `bins` equal-width bins (the counts of histogram_counts),
/// drawn as boxes (plots/histogram.gp; CSV rows centre,count). Throws as histogram_counts does, or
/// when gnuplot is missing or fails.
void histogram(const std::vector<double>& values, int bins, const std::string& title,
               const std::string& path, const PlotOptions& options = {});

/// A dashed horizontal reference line of a panel (e.g. a cost threshold).
struct ReferenceLine {
  std::string name;  ///< legend entry
  double y = 0.0;    ///< height
};

/// One panel of a stacked plot: its own series, axes, title and reference lines.
struct Panel {
  std::vector<Series> series;             ///< curves (at least one)
  LinePlotAxes axes;                      ///< labels and scales
  std::string title;                      ///< panel title (none by default)
  std::vector<ReferenceLine> references;  ///< dashed lines (none by default)
};

/// Panels stacked top to bottom in one picture (plots/curves.gp), each drawn like
/// line_plot plus its dashed reference lines; the CSV holds the series of every panel in
/// order, one block each. Throws InputError on no panel, a panel
/// that line_plot would reject, a non-finite or (on a log y axis) non-positive reference,
/// or when gnuplot is missing or fails.
void stacked_plot(const std::vector<Panel>& panels, const std::string& title,
                  const std::string& path, const PlotOptions& options = {});

/// One bar with an interval: drawn at `value`, error bar from `low` to `high`.
struct Bar {
  std::string name;  ///< label under the bar
  double value = 0;  ///< height (may be negative)
  double low = 0;    ///< lower end of the interval, <= value
  double high = 0;   ///< upper end of the interval, >= value
};

/// The CSV rows bar_chart() writes, one per bar:
/// `<index>,<value>,<low>,<high>,"<name>"` with index 0, 1, ... Throws InputError on no
/// bar, a non-finite number or low > value or value > high (naming the bar).
std::string bar_chart_data(const std::vector<Bar>& bars);

/// Bars from zero with error bars (plots/bars.gp: the y range holds zero and every
/// interval), one colour, names under the bars.
/// Throws as bar_chart_data does, or when gnuplot is missing or fails.
void bar_chart(const std::vector<Bar>& bars, const std::string& y_label, const std::string& title,
               const std::string& path, const PlotOptions& options = {});

/// A filled circle of a top-down scene.
struct SceneCircle {
  double x = 0, y = 0;   ///< centre
  double radius = 0;     ///< radius (> 0)
  std::string colour;    ///< colour "#rrggbb", e.g. "#3182bd"
  double opacity = 0.5;  ///< fill opacity in [0, 1]
  bool outline = false;  ///< draw only the outline (no fill)
};

/// A filled axis-aligned rectangle of a top-down scene.
struct SceneRect {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  ///< corners, x0 < x1 and y0 < y1
  std::string colour;                     ///< colour "#rrggbb"
  double opacity = 0.5;                   ///< fill opacity in [0, 1]
  bool outline = false;                   ///< draw only the outline (no fill)
};

/// An arrow of a top-down scene.
struct SceneArrow {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  ///< tail and head
  std::string colour;                     ///< colour "#rrggbb"
};

/// A legend entry: a filled square of `colour` named `name`.
struct SceneKey {
  std::string name;
  std::string colour;
};

/// Everything a top-down scene shows, in drawing order (rectangles, then circles,
/// then arrows), inside the view [x_min, x_max] x [y_min, y_max] at equal scale.
struct Scene {
  double x_min = -1, x_max = 1, y_min = -1, y_max = 1;  ///< the view
  std::vector<SceneRect> rects;
  std::vector<SceneCircle> circles;
  std::vector<SceneArrow> arrows;
  std::vector<SceneKey> keys;  ///< legend
};

/// Draws `scene` from above (plots/scene.gp: x right, y up, equal scale). The CSV holds
/// three blocks: rectangles, circles, arrows (colours as 0xAARRGGBB integers). Throws
/// InputError on an empty view, a non-finite number, a circle radius <= 0, an opacity
/// outside [0, 1] or a colour that is not "#rrggbb", or when gnuplot is missing or fails.
void scene_plot(const Scene& scene, const std::string& title, const std::string& path,
                const PlotOptions& options = {});

}  // namespace mice::plot
