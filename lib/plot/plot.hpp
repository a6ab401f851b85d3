// PNG pictures drawn by gnuplot: heatmaps of grid values, line plots, histograms.
// Each function writes a gnuplot script with the data inline, runs gnuplot on it
// and renames the finished picture onto `path`, so a failed run leaves no file.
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
};

/// True when `options.gnuplot` names an executable file (directly or on PATH).
bool gnuplot_available(const PlotOptions& options = {});

/// Heatmap of a W x H grid: `values` has H rows and W columns, values(y, x) is cell (x, y),
/// drawn with y = 0 at the bottom. `labels`, when not empty, holds W * H strings
/// (index y * W + x; UTF-8 arrows work) written in the middle of the cells.
/// Throws InputError on bad sizes or non-finite values, or when gnuplot is missing or fails.
void heatmap(const RowMat& values, const std::string& title, const std::string& path,
             const std::vector<std::string>& labels = {}, const PlotOptions& options = {});

/// One named curve of a line plot: points (x[k], y[k]).
struct Series {
  std::string name;       ///< legend entry
  std::vector<double> x;  ///< abscissae
  std::vector<double> y;  ///< ordinates, same length as x
};

/// Axis labels and scales of a line plot.
struct LinePlotAxes {
  std::string x_label;  ///< text under the x axis (none by default)
  std::string y_label;  ///< text beside the y axis (none by default)
  bool log_x = false;   ///< logarithmic x axis (every x must then be > 0)
  bool log_y = false;   ///< logarithmic y axis (every y must then be > 0)
};

/// Line plot of one or more series (lines with points, one legend entry each).
/// Throws InputError on empty or mismatched series, non-finite values, non-positive
/// values on a log axis, or when gnuplot is missing or fails.
void line_plot(const std::vector<Series>& series, const LinePlotAxes& axes,
               const std::string& title, const std::string& path, const PlotOptions& options = {});

/// Counts of `values` in `bins` equal-width bins spanning [min, max] (the last bin is
/// closed on the right); a constant sample puts everything in bin 0. Throws InputError
/// when `bins` < 1, `values` is empty or holds a non-finite number.
std::vector<Index> histogram_counts(const std::vector<double>& values, int bins);

/// Histogram of `values` with `bins` equal-width bins (the counts of histogram_counts),
/// drawn as boxes. Throws as histogram_counts does, or when gnuplot is missing or fails.
void histogram(const std::vector<double>& values, int bins, const std::string& title,
               const std::string& path, const PlotOptions& options = {});

}  // namespace mice::plot
