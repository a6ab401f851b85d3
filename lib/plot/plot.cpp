// Runs gnuplot on generated scripts (data inline as datablocks) and installs the
// finished PNG atomically.
#include "lib/plot/plot.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>
#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "lib/error.hpp"

extern char** environ;

namespace mice::plot {

namespace {

namespace fs = std::filesystem;

// A gnuplot single-quoted string: quotes doubled, line breaks flattened.
std::string quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'')
      out += "''";
    else if (c == '\n' || c == '\r')
      out += ' ';
    else
      out += c;
  }
  return out + "'";
}

// A double-quoted data field (double quotes cannot be escaped inside data, so they
// become single quotes).
std::string data_string(const std::string& text) {
  std::string out = "\"";
  for (char c : text) out += (c == '"' || c == '\n' || c == '\r') ? '\'' : c;
  return out + "\"";
}

// A number that round-trips exactly.
std::string num(double v) { return fmt::format("{:.17g}", v); }

// Throws InputError naming `where` unless `v` is finite.
void require_finite(double v, const std::string& where) {
  if (!std::isfinite(v)) throw InputError(where, "value must be finite, got " + num(v));
}

// A fresh file made by mkstemp under the temporary folder; returns its path.
std::string make_temp_file(const std::string& stem) {
  std::string pattern = (fs::temp_directory_path() / (stem + "-XXXXXX")).string();
  const int fd = ::mkstemp(pattern.data());
  if (fd < 0) throw InputError(pattern, "cannot create a temporary file");
  ::close(fd);
  return pattern;
}

// The whole content of a text file (empty when unreadable).
std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The last few lines of gnuplot's error output that hold text (not the caret line), on one line.
std::string tail_lines(const std::string& text, int lines) {
  std::vector<std::string> all;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (std::any_of(line.begin(), line.end(), [](unsigned char c) { return std::isalnum(c); }))
      all.push_back(line);
  std::string out;
  for (std::size_t k = all.size() > std::size_t(lines) ? all.size() - lines : 0; k < all.size();
       ++k)
    out += (out.empty() ? "" : " | ") + all[k];
  return out.empty() ? "no error output" : out;
}

// Runs gnuplot on `script`; returns its exit status (-1 when it could not start) and
// fills `errors` with what it printed on stderr.
int run_gnuplot(const std::string& program, const std::string& script, std::string& errors) {
  const std::string script_file = make_temp_file("mice-plot-script");
  const std::string error_file = make_temp_file("mice-plot-stderr");
  {
    std::ofstream out(script_file);
    out << script;
  }

  // Spawn without a shell: stdout to /dev/null, stderr to a file.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, error_file.c_str(), O_WRONLY | O_TRUNC,
                                   0);
  std::string arg0 = program, arg1 = script_file;
  char* argv[] = {arg0.data(), arg1.data(), nullptr};
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, program.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  int status = -1;
  if (spawned == 0) {
    int wait_status = 0;
    if (::waitpid(pid, &wait_status, 0) == pid)
      status = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : 128 + WTERMSIG(wait_status);
  }
  errors = spawned == 0 ? read_text(error_file)
                        : std::string("could not start: ") + std::strerror(spawned);
  std::error_code ignored;
  fs::remove(script_file, ignored);
  fs::remove(error_file, ignored);
  return status;
}

// Draws `body` (gnuplot commands after terminal and output are set) into `path`:
// a temporary PNG next to the target, renamed onto it once gnuplot succeeded.
void render(const std::string& body, const std::string& path, const PlotOptions& options) {
  if (!gnuplot_available(options))
    throw InputError("gnuplot", "program '" + options.gnuplot +
                                    "' not found; install gnuplot (Debian: gnuplot-nox)");
  if (options.width_px < 16 || options.height_px < 16)
    throw InputError("plot size", "width and height must be >= 16 pixels");

  // A temporary name unique to this process and call.
  static std::atomic<int> counter{0};
  const std::string temp =
      fmt::format("{}.tmp-{}-{}", path, static_cast<long>(::getpid()), counter++);
  const std::string script = fmt::format(
      "set terminal pngcairo noenhanced size {},{} font 'sans,11'\n"
      "set encoding utf8\nset output {}\n{}\nunset output\n",
      options.width_px, options.height_px, quote(temp), body);

  // Run, then check the picture really exists before installing it.
  std::string errors;
  const int status = run_gnuplot(options.gnuplot, script, errors);
  std::error_code ec;
  const bool made = fs::is_regular_file(temp, ec) && fs::file_size(temp, ec) > 0;
  if (status != 0 || !made) {
    fs::remove(temp, ec);
    throw InputError(
        path, fmt::format("gnuplot failed (exit status {}): {}", status, tail_lines(errors, 3)));
  }
  fs::rename(temp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw InputError(path, "cannot rename the finished picture: " + ec.message());
  }
}

// Throws InputError naming the series on empty or mismatched series, non-finite values,
// or non-positive values on a log axis.
void check_series(const std::vector<Series>& series, const LinePlotAxes& axes) {
  if (series.empty()) throw InputError("line_plot", "no series to draw");
  for (std::size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    const std::string where = "series '" + s.name + "'";
    if (s.x.empty() || s.x.size() != s.y.size())
      throw InputError(where, fmt::format("needs as many x as y values and at least one, got {} "
                                          "and {}",
                                          s.x.size(), s.y.size()));
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      require_finite(s.x[i], where + " x[" + std::to_string(i) + "]");
      require_finite(s.y[i], where + " y[" + std::to_string(i) + "]");
      if (axes.log_x && s.x[i] <= 0)
        throw InputError(where, "x must be > 0 on a log axis, got " + num(s.x[i]));
      if (axes.log_y && s.y[i] <= 0)
        throw InputError(where, "y must be > 0 on a log axis, got " + num(s.y[i]));
    }
    if (s.y_low.empty() && s.y_high.empty()) continue;
    if (s.y_low.size() != s.y.size() || s.y_high.size() != s.y.size())
      throw InputError(where, "a band needs y_low and y_high as long as y");
    for (std::size_t i = 0; i < s.y.size(); ++i) {
      require_finite(s.y_low[i], where + " y_low[" + std::to_string(i) + "]");
      require_finite(s.y_high[i], where + " y_high[" + std::to_string(i) + "]");
      if (s.y_low[i] > s.y_high[i])
        throw InputError(where, "y_low > y_high at point " + std::to_string(i));
    }
  }
}

// Appends the axes set-up and one datablock per series (named <block>0, <block>1, ...)
// to `body`, and the matching "plot ..." command to `plot`. Points only on short curves.
void add_curves(const std::vector<Series>& series, const LinePlotAxes& axes, const std::string& key,
                const std::string& block, std::string& body, std::string& plot) {
  body += fmt::format("set xlabel {}\nset ylabel {}\nset grid\nset key {}\n", quote(axes.x_label),
                      quote(axes.y_label), key);
  if (axes.log_x) body += "set logscale x\n";
  if (axes.log_y) body += "set logscale y\n";
  plot = "plot ";
  for (std::size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    const bool band = !s.y_low.empty();
    body += fmt::format("${}{} << EOD\n", block, k);
    for (std::size_t i = 0; i < s.x.size(); ++i)
      body += band ? fmt::format("{} {} {} {}\n", num(s.x[i]), num(s.y[i]), num(s.y_low[i]),
                                 num(s.y_high[i]))
                   : fmt::format("{} {}\n", num(s.x[i]), num(s.y[i]));
    body += "EOD\n";
    // The band first (shaded, same colour, no legend entry), then the curve.
    if (band)
      plot += fmt::format(
          "{}${}{} using 1:3:4 with filledcurves fs transparent solid 0.2 "
          "noborder lc {} notitle",
          k ? ", " : "", block, k, k + 1);
    plot += fmt::format("{}${}{} using 1:2 with {} lw 2 lc {} title {}", k || band ? ", " : "",
                        block, k, s.x.size() <= 50 ? "linespoints" : "lines", k + 1, quote(s.name));
  }
}

}  // namespace

bool gnuplot_available(const PlotOptions& options) {
  const std::string& program = options.gnuplot;
  if (program.empty()) return false;
  if (program.find('/') != std::string::npos) return ::access(program.c_str(), X_OK) == 0;
  const char* path_env = std::getenv("PATH");
  std::istringstream dirs(path_env ? path_env : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/" + program;
    if (::access(candidate.c_str(), X_OK) == 0 && !fs::is_directory(candidate)) return true;
  }
  return false;
}

void heatmap(const RowMat& values, const std::string& title, const std::string& path,
             const std::vector<std::string>& labels, const PlotOptions& options) {
  const Index H = values.rows(), W = values.cols();
  if (W < 1 || H < 1) throw InputError("heatmap", "the grid must have at least one cell");
  if (!labels.empty() && Index(labels.size()) != W * H)
    throw InputError("heatmap labels",
                     fmt::format("expected {} labels (W * H), got {}", W * H, labels.size()));
  for (Index y = 0; y < H; ++y)
    for (Index x = 0; x < W; ++x)
      require_finite(values(y, x), fmt::format("heatmap cell ({},{})", x, y));

  // Frame: square cells centred on integer coordinates, a light-to-red palette.
  std::string body = fmt::format(
      "set title {}\nset xrange [-0.5:{}]\nset yrange [-0.5:{}]\nset size ratio -1\n"
      "set xlabel 'x'\nset ylabel 'y'\nset tics out\n"
      "set palette defined (0 '#ffffcc', 1 '#feb24c', 2 '#f03b20')\n",
      quote(title), num(W - 0.5), num(H - 0.5));
  if (W <= 25) body += "set xtics 1\n";
  if (H <= 25) body += "set ytics 1\n";
  const double lo = values.minCoeff(), hi = values.maxCoeff();
  if (lo == hi) body += fmt::format("set cbrange [{}:{}]\n", num(lo - 0.5), num(hi + 0.5));

  // Data: one line per cell, then the labels.
  body += "$grid << EOD\n";
  for (Index y = 0; y < H; ++y)
    for (Index x = 0; x < W; ++x) body += fmt::format("{} {} {}\n", x, y, num(values(y, x)));
  body += "EOD\n";
  std::string plot = "plot $grid using 1:2:3 with image notitle";
  if (!labels.empty()) {
    body += "$labels << EOD\n";
    for (Index y = 0; y < H; ++y)
      for (Index x = 0; x < W; ++x)
        body += fmt::format("{} {} {}\n", x, y, data_string(labels[y * W + x]));
    body += "EOD\n";
    plot += ", $labels using 1:2:3 with labels font ',16' notitle";
  }
  render(body + plot + "\n", path, options);
}

void line_plot(const std::vector<Series>& series, const LinePlotAxes& axes,
               const std::string& title, const std::string& path, const PlotOptions& options) {
  check_series(series, axes);
  std::string body = fmt::format("set title {}\n", quote(title));
  std::string plot;
  add_curves(series, axes, options.key, "s", body, plot);
  render(body + plot + "\n", path, options);
}

void stacked_plot(const std::vector<Panel>& panels, const std::string& title,
                  const std::string& path, const PlotOptions& options) {
  if (panels.empty()) throw InputError("stacked_plot", "no panel to draw");
  for (std::size_t k = 0; k < panels.size(); ++k) {
    check_series(panels[k].series, panels[k].axes);
    for (const ReferenceLine& r : panels[k].references) {
      require_finite(r.y, "reference '" + r.name + "'");
      if (panels[k].axes.log_y && r.y <= 0)
        throw InputError("reference '" + r.name + "'", "must be > 0 on a log axis");
    }
  }

  // One multiplot row per panel; the reference lines as dashed constant functions.
  std::string body =
      fmt::format("set multiplot layout {},1 title {}\n", panels.size(), quote(title));
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const Panel& panel = panels[k];
    body += fmt::format("set title {}\nunset logscale\n", quote(panel.title));
    std::string plot;
    add_curves(panel.series, panel.axes, options.key, fmt::format("p{}s", k), body, plot);
    for (const ReferenceLine& r : panel.references)
      plot +=
          fmt::format(", {} with lines dt 2 lw 2 lc rgb 'black' title {}", num(r.y), quote(r.name));
    body += plot + "\n";
  }
  render(body + "unset multiplot\n", path, options);
}

std::string bar_chart_data(const std::vector<Bar>& bars) {
  if (bars.empty()) throw InputError("bar_chart", "no bar to draw");
  std::string data;
  for (std::size_t k = 0; k < bars.size(); ++k) {
    const Bar& b = bars[k];
    const std::string where = "bar '" + b.name + "'";
    require_finite(b.value, where + " value");
    require_finite(b.low, where + " low");
    require_finite(b.high, where + " high");
    if (b.low > b.value || b.value > b.high)
      throw InputError(where, "needs low <= value <= high, got " + num(b.low) + ", " +
                                  num(b.value) + ", " + num(b.high));
    data += fmt::format("{} {} {} {} {}\n", k, num(b.value), num(b.low), num(b.high),
                        data_string(b.name));
  }
  return data;
}

void bar_chart(const std::vector<Bar>& bars, const std::string& y_label, const std::string& title,
               const std::string& path, const PlotOptions& options) {
  const std::string data = bar_chart_data(bars);

  // The y range holds zero (where the bars start) and every interval, with a margin.
  double lo = 0.0, hi = 0.0;
  for (const Bar& b : bars) lo = std::min(lo, b.low), hi = std::max(hi, b.high);
  const double margin = hi > lo ? 0.05 * (hi - lo) : 1.0;
  const std::string body = fmt::format(
      "set title {}\nset ylabel {}\nset grid y\nset xrange [-0.6:{}]\nset yrange [{}:{}]\n"
      "set xzeroaxis lt -1\n"
      "set style fill solid 0.6 border lc rgb 'black'\nset boxwidth 0.6 absolute\n"
      "$bars << EOD\n{}EOD\n"
      "plot $bars using 1:2:xtic(5) with boxes lc rgb '#3182bd' notitle, "
      "$bars using 1:2:3:4 with yerrorbars lc rgb 'black' lw 2 pt 7 notitle\n",
      quote(title), quote(y_label), num(double(bars.size()) - 0.4), num(lo - margin),
      num(hi + margin), data);
  render(body, path, options);
}

std::vector<Index> histogram_counts(const std::vector<double>& values, int bins) {
  if (bins < 1) throw InputError("histogram bins", "must be >= 1, got " + std::to_string(bins));
  if (values.empty()) throw InputError("histogram", "no values");
  for (std::size_t i = 0; i < values.size(); ++i)
    require_finite(values[i], "histogram value[" + std::to_string(i) + "]");
  const auto [lo_it, hi_it] = std::minmax_element(values.begin(), values.end());
  const double lo = *lo_it, hi = *hi_it;
  std::vector<Index> counts(bins, 0);
  const double width = (hi - lo) / bins;
  for (double v : values) {
    const Index k = width > 0 ? static_cast<Index>(std::floor((v - lo) / width)) : 0;
    ++counts[std::clamp<Index>(k, 0, bins - 1)];
  }
  return counts;
}

void histogram(const std::vector<double>& values, int bins, const std::string& title,
               const std::string& path, const PlotOptions& options) {
  const std::vector<Index> counts = histogram_counts(values, bins);
  const auto [lo_it, hi_it] = std::minmax_element(values.begin(), values.end());
  const double lo = *lo_it;
  const double width = *hi_it > lo ? (*hi_it - lo) / bins : 1.0;

  // Boxes centred on the bins.
  std::string body = fmt::format(
      "set title {}\nset xlabel 'value'\nset ylabel 'count'\nset yrange [0:*]\nset grid y\n"
      "set style fill solid 0.6 border lc rgb 'black'\nset boxwidth {} absolute\n$h << EOD\n",
      quote(title), num(width));
  for (int k = 0; k < bins; ++k)
    body += fmt::format("{} {}\n", num(lo + (k + 0.5) * width), counts[k]);
  body += "EOD\nplot $h using 1:2 with boxes lc rgb '#3182bd' notitle\n";
  render(body, path, options);
}

void scene_plot(const Scene& scene, const std::string& title, const std::string& path,
                const PlotOptions& options) {
  // check the view and every shape before gnuplot runs
  for (double v : {scene.x_min, scene.x_max, scene.y_min, scene.y_max}) require_finite(v, "view");
  if (!(scene.x_min < scene.x_max && scene.y_min < scene.y_max))
    throw InputError("scene", "the view must have x_min < x_max and y_min < y_max");
  const auto fill = [](double opacity, bool outline, const std::string& where) {
    if (!(opacity >= 0 && opacity <= 1)) throw InputError(where, "opacity must be in [0, 1]");
    return outline ? std::string("fs empty border lw 2")
                   : fmt::format("fs transparent solid {} noborder", num(opacity));
  };

  // frame at equal scale, then one gnuplot object per shape
  std::string body = fmt::format(
      "set title {}\nset xrange [{}:{}]\nset yrange [{}:{}]\nset size ratio -1\n"
      "set xlabel 'x'\nset ylabel 'y'\nset grid\nset key outside right top\n",
      quote(title), num(scene.x_min), num(scene.x_max), num(scene.y_min), num(scene.y_max));
  int object = 1;
  for (std::size_t i = 0; i < scene.rects.size(); ++i) {
    const SceneRect& r = scene.rects[i];
    const std::string where = fmt::format("scene rectangle {}", i);
    for (double v : {r.x0, r.y0, r.x1, r.y1}) require_finite(v, where);
    body += fmt::format("set object {} rect from {},{} to {},{} fc rgb {} {} back\n", object++,
                        num(r.x0), num(r.y0), num(r.x1), num(r.y1), quote(r.colour),
                        fill(r.opacity, r.outline, where));
  }
  for (std::size_t i = 0; i < scene.circles.size(); ++i) {
    const SceneCircle& c = scene.circles[i];
    const std::string where = fmt::format("scene circle {}", i);
    for (double v : {c.x, c.y, c.radius}) require_finite(v, where);
    if (!(c.radius > 0)) throw InputError(where, "radius must be > 0");
    body += fmt::format("set object {} circle at {},{} size {} fc rgb {} {} front\n", object++,
                        num(c.x), num(c.y), num(c.radius), quote(c.colour),
                        fill(c.opacity, c.outline, where));
  }
  for (std::size_t i = 0; i < scene.arrows.size(); ++i) {
    const SceneArrow& a = scene.arrows[i];
    for (double v : {a.x0, a.y0, a.x1, a.y1}) require_finite(v, fmt::format("scene arrow {}", i));
    body += fmt::format("set arrow from {},{} to {},{} lw 2 lc rgb {} front\n", num(a.x0),
                        num(a.y0), num(a.x1), num(a.y1), quote(a.colour));
  }

  // the legend as invisible curves; an empty legend still needs one plot element
  std::string plot = "plot NaN notitle";
  for (const SceneKey& k : scene.keys) {
    plot += fmt::format(", NaN with boxes fs solid 0.6 lc rgb {} title {}", quote(k.colour),
                        quote(k.name));
  }
  render(body + plot + "\n", path, options);
}

}  // namespace mice::plot
