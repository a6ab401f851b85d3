// Writes each picture's data as CSV, sends the recipe's variables and the recipe of
// plots/*.gp to gnuplot through gnuplot-iostream, and installs the finished PNG and CSV
// atomically.
#include "lib/plot/plot.hpp"

#include <unistd.h>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gnuplot-iostream.h>
#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "lib/error.hpp"
#include "lib/plot/recipes.hpp"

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

// A double-quoted CSV field (gnuplot cannot escape a double quote inside one, so double
// quotes become single quotes).
std::string data_string(const std::string& text) {
  std::string out = "\"";
  for (char c : text) out += (c == '"' || c == '\n' || c == '\r') ? '\'' : c;
  return out + "\"";
}

// A number that round-trips exactly.
std::string num(double v) { return fmt::format("{:.17g}", v); }

// A shell single-quoted word (for the command line gnuplot-iostream hands to popen).
std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Throws InputError naming `where` unless `v` is finite.
void require_finite(double v, const std::string& where) {
  if (!std::isfinite(v)) throw InputError(where, "value must be finite, got " + num(v));
}

// The gnuplot variables a recipe reads, as assignments sent before the recipe.
class Variables {
 public:
  Variables& text(const std::string& name, const std::string& value) {
    script_ += name + " = " + quote(value) + "\n";
    return *this;
  }
  Variables& number(const std::string& name, double value) {
    script_ += name + " = " + num(value) + "\n";
    return *this;
  }
  // A gnuplot array; an empty list becomes one unused element (gnuplot has no empty array).
  Variables& texts(const std::string& name, const std::vector<std::string>& values) {
    std::vector<std::string> items;
    for (const std::string& v : values) items.push_back(quote(v));
    return array(name, items.empty() ? std::vector<std::string>{"''"} : items);
  }
  Variables& numbers(const std::string& name, const std::vector<double>& values) {
    std::vector<std::string> items;
    for (double v : values) items.push_back(num(v));
    return array(name, items.empty() ? std::vector<std::string>{"0"} : items);
  }
  const std::string& script() const { return script_; }

 private:
  Variables& array(const std::string& name, const std::vector<std::string>& items) {
    script_ += fmt::format("array {}[{}] = [{}]\n", name, items.size(), fmt::join(items, ", "));
    return *this;
  }
  std::string script_;
};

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

// Sends `script` to `program` through a gnuplot-iostream pipe; returns the program's exit
// status and fills `errors` with what it printed on stderr. The shell around it records
// the status and then reads the rest of the pipe, so an early exit never breaks our writes.
int run_gnuplot(const std::string& program, const std::string& script, std::string& errors) {
  const std::string error_file = make_temp_file("mice-plot-stderr");
  const std::string status_file = make_temp_file("mice-plot-status");
  const std::string command =
      fmt::format("{} 2>{}; echo $? >{}; cat >/dev/null", shell_quote(program),
                  shell_quote(error_file), shell_quote(status_file));
  std::string failure;
  try {
    gnuplotio::Gnuplot gp(command);
    gp << script << std::flush;
  } catch (const std::exception& e) {  // the pipe could not be opened
    failure = e.what();
  }
  // The Gnuplot destructor waited for the shell, so both files are complete.
  errors = failure.empty() ? read_text(error_file) : failure;
  const std::string status = failure.empty() ? read_text(status_file) : "";
  std::error_code ignored;
  fs::remove(error_file, ignored);
  fs::remove(status_file, ignored);
  return status.empty() ? -1 : std::atoi(status.c_str());
}

// Whether the PNG file `path` is complete: it ends with the IEND chunk (length 0, type
// "IEND", CRC AE 42 60 82; PNG specification section 11.2.5). gnuplot does not report a
// short write (a full disk leaves a truncated file and exit status 0).
bool png_complete(const std::string& path) {
  static constexpr unsigned char kIend[12] = {0,   0,   0,    0,    'I',  'E',
                                              'N', 'D', 0xAE, 0x42, 0x60, 0x82};
  std::ifstream in(path, std::ios::binary);
  if (!in.seekg(-12, std::ios::end)) return false;
  unsigned char tail[12];
  if (!in.read(reinterpret_cast<char*>(tail), 12)) return false;
  return std::equal(tail, tail + 12, kIend);
}

// Draws the picture `path` with recipe plots/<name>.gp: writes `data` to a temporary CSV
// and the PNG to a temporary name next to the targets, and renames both onto `path` and
// data_file(path) once gnuplot succeeded; on failure it removes both.
void render(std::string_view name, Variables vars, const std::string& data, const std::string& path,
            const PlotOptions& options) {
  if (!gnuplot_available(options))
    throw InputError("gnuplot", "program '" + options.gnuplot +
                                    "' not found; install gnuplot (Debian: gnuplot-nox)");
  if (options.width_px < 16 || options.height_px < 16)
    throw InputError("plot size", "width and height must be >= 16 pixels");
  const std::string csv = data_file(path);
  if (csv == path) throw InputError(path, "a picture cannot be named like its data (.csv)");

  // Temporary names unique to this process and call.
  static std::atomic<int> counter{0};
  const std::string tag = fmt::format(".tmp-{}-{}", static_cast<long>(::getpid()), counter++);
  const std::string temp_png = path + tag, temp_csv = csv + tag;
  std::error_code ec;
  const auto discard = [&] {
    std::error_code ignored;
    fs::remove(temp_png, ignored);
    fs::remove(temp_csv, ignored);
  };
  {
    std::ofstream out(temp_csv);
    out << data;
    out.close();  // a full disk may show only when the last block is written
    if (!out) {
      discard();
      throw InputError(csv, std::string("cannot write the picture's data: ") +
                                std::strerror(errno != 0 ? errno : EIO));
    }
  }

  // The variables, then plots/common.gp (the terminal), then the recipe.
  vars.text("data", temp_csv)
      .text("out", temp_png)
      .number("width", options.width_px)
      .number("height", options.height_px);
  const std::string script =
      vars.script() + std::string(recipe("common").text) + std::string(recipe(name).text) + "\n";

  // Run, then check the picture really exists before installing it.
  std::string errors;
  const int status = run_gnuplot(options.gnuplot, script, errors);
  const bool made = fs::is_regular_file(temp_png, ec) && fs::file_size(temp_png, ec) > 0;
  if (status != 0 || !made) {
    discard();
    throw InputError(
        path, fmt::format("gnuplot failed (exit status {}): {}", status, tail_lines(errors, 3)));
  }
  if (path.ends_with(".png") && !png_complete(temp_png)) {
    discard();
    throw InputError(path,
                     "the picture gnuplot wrote is truncated (no IEND chunk; is the disk "
                     "full?); nothing was installed");
  }
  // The data first, so that a picture is never newer than its data.
  fs::rename(temp_csv, csv, ec);
  if (!ec) fs::rename(temp_png, path, ec);
  if (ec) {
    discard();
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

// Draws `panels` with plots/curves.gp: one CSV block per series (x,y,low,high), the
// panel and series settings as arrays.
void draw_curves(const std::vector<Panel>& panels, const std::string& title,
                 const std::string& path, const PlotOptions& options) {
  std::vector<std::string> panel_title, panel_xlabel, panel_ylabel, series_name, ref_name;
  std::vector<double> panel_logx, panel_logy, panel_first, panel_last, ref_first, ref_last;
  std::vector<double> series_points, ref_y;
  std::string data;
  for (const Panel& panel : panels) {
    panel_title.push_back(panel.title);
    panel_xlabel.push_back(panel.axes.x_label);
    panel_ylabel.push_back(panel.axes.y_label);
    panel_logx.push_back(panel.axes.log_x);
    panel_logy.push_back(panel.axes.log_y);
    panel_first.push_back(double(series_name.size() + 1));
    ref_first.push_back(double(ref_y.size() + 1));
    for (const Series& s : panel.series) {
      // Blocks are separated by two blank lines; a band-less series has low = high = y.
      data += fmt::format("{}# {}\n", series_name.empty() ? "" : "\n\n", s.name);
      const bool band = !s.y_low.empty();
      for (std::size_t i = 0; i < s.x.size(); ++i)
        data += fmt::format("{},{},{},{}\n", num(s.x[i]), num(s.y[i]),
                            num(band ? s.y_low[i] : s.y[i]), num(band ? s.y_high[i] : s.y[i]));
      series_name.push_back(s.name);
      series_points.push_back(s.x.size() <= 50);  // points only on short curves
    }
    for (const ReferenceLine& r : panel.references) {
      ref_y.push_back(r.y);
      ref_name.push_back(r.name);
    }
    panel_last.push_back(double(series_name.size()));
    ref_last.push_back(double(ref_y.size()));
  }
  Variables vars;
  vars.text("title", title)
      .text("key", options.key)
      .number("panels", double(panels.size()))
      .texts("panel_title", panel_title)
      .texts("panel_xlabel", panel_xlabel)
      .texts("panel_ylabel", panel_ylabel)
      .numbers("panel_logx", panel_logx)
      .numbers("panel_logy", panel_logy)
      .numbers("panel_first", panel_first)
      .numbers("panel_last", panel_last)
      .numbers("ref_first", ref_first)
      .numbers("ref_last", ref_last)
      .texts("series_name", series_name)
      .numbers("series_points", series_points)
      .numbers("ref_y", ref_y)
      .texts("ref_name", ref_name);
  render("curves", vars, data, path, options);
}

// The 0xAARRGGBB integer of colour "#rrggbb" at `opacity` (AA is gnuplot's transparency);
// an outline is drawn opaque.
long argb(const std::string& colour, double opacity, bool outline, const std::string& where) {
  const bool hex = colour.size() == 7 && colour[0] == '#' &&
                   std::all_of(colour.begin() + 1, colour.end(),
                               [](unsigned char c) { return std::isxdigit(c); });
  if (!hex) throw InputError(where, "colour must be \"#rrggbb\", got '" + colour + "'");
  if (!(opacity >= 0 && opacity <= 1)) throw InputError(where, "opacity must be in [0, 1]");
  const long alpha = outline ? 0 : std::lround((1.0 - opacity) * 255.0);
  return (alpha << 24) | std::stol(colour.substr(1), nullptr, 16);
}

}  // namespace

std::string data_file(const std::string& picture) {
  return fs::path(picture).replace_extension(".csv").string();
}

const Recipe& recipe(std::string_view name) {
  for (const Recipe& r : recipes())
    if (r.name == name) return r;
  throw InputError("recipe", "no plots/" + std::string(name) + ".gp in this build");
}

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
             const std::vector<std::string>& labels, const GridMarks& marks,
             const PlotOptions& options) {
  const Index H = values.rows(), W = values.cols();
  if (W < 1 || H < 1) throw InputError("heatmap", "the grid must have at least one cell");
  if (!labels.empty() && Index(labels.size()) != W * H)
    throw InputError("heatmap labels",
                     fmt::format("expected {} labels (W * H), got {}", W * H, labels.size()));
  for (Index y = 0; y < H; ++y)
    for (Index x = 0; x < W; ++x)
      require_finite(values(y, x), fmt::format("heatmap cell ({},{})", x, y));

  // The marks of each cell, space-separated.
  std::vector<std::string> cell_marks(W * H);
  const auto mark = [&](const std::vector<Index>& cells, const std::string& word) {
    for (Index c : cells) {
      if (c < 0 || c >= W * H)
        throw InputError("heatmap " + word, fmt::format("cell {} is outside the grid", c));
      cell_marks[c] += (cell_marks[c].empty() ? "" : " ") + word;
    }
  };
  mark(marks.hazards, "hazard");
  mark(marks.starts, "start");
  mark(marks.goals, "goal");

  // One row per cell.
  std::string data = "# x,y,value,label,marks\n";
  for (Index y = 0; y < H; ++y)
    for (Index x = 0; x < W; ++x)
      data += fmt::format("{},{},{},{},{}\n", x, y, num(values(y, x)),
                          data_string(labels.empty() ? "" : labels[y * W + x]),
                          data_string(cell_marks[y * W + x]));
  render("heatmap", Variables().text("title", title), data, path, options);
}

void line_plot(const std::vector<Series>& series, const LinePlotAxes& axes,
               const std::string& title, const std::string& path, const PlotOptions& options) {
  check_series(series, axes);
  draw_curves({Panel{series, axes, title, {}}}, "", path, options);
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
  draw_curves(panels, title, path, options);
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
    data += fmt::format("{},{},{},{},{}\n", k, num(b.value), num(b.low), num(b.high),
                        data_string(b.name));
  }
  return data;
}

void bar_chart(const std::vector<Bar>& bars, const std::string& y_label, const std::string& title,
               const std::string& path, const PlotOptions& options) {
  const std::string data = bar_chart_data(bars);
  render("bars", Variables().text("title", title).text("ylabel", y_label),
         "# index,value,low,high,name\n" + data, path, options);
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

  // One row per bin, at its centre.
  std::string data = "# centre,count\n";
  for (int k = 0; k < bins; ++k)
    data += fmt::format("{},{}\n", num(lo + (k + 0.5) * width), counts[k]);
  render("histogram", Variables().text("title", title).number("binwidth", width), data, path,
         options);
}

void scene_plot(const Scene& scene, const std::string& title, const std::string& path,
                const PlotOptions& options) {
  // The view, then one block per kind of shape, each shape checked.
  for (double v : {scene.x_min, scene.x_max, scene.y_min, scene.y_max}) require_finite(v, "view");
  if (!(scene.x_min < scene.x_max && scene.y_min < scene.y_max))
    throw InputError("scene", "the view must have x_min < x_max and y_min < y_max");
  std::string data = "# rectangles x0,y0,x1,y1,argb,outline\n";
  for (std::size_t i = 0; i < scene.rects.size(); ++i) {
    const SceneRect& r = scene.rects[i];
    const std::string where = fmt::format("scene rectangle {}", i);
    for (double v : {r.x0, r.y0, r.x1, r.y1}) require_finite(v, where);
    data += fmt::format("{},{},{},{},{},{}\n", num(r.x0), num(r.y0), num(r.x1), num(r.y1),
                        argb(r.colour, r.opacity, r.outline, where), int(r.outline));
  }
  data += "\n\n# circles x,y,radius,argb,outline\n";
  for (std::size_t i = 0; i < scene.circles.size(); ++i) {
    const SceneCircle& c = scene.circles[i];
    const std::string where = fmt::format("scene circle {}", i);
    for (double v : {c.x, c.y, c.radius}) require_finite(v, where);
    if (!(c.radius > 0)) throw InputError(where, "radius must be > 0");
    data += fmt::format("{},{},{},{},{}\n", num(c.x), num(c.y), num(c.radius),
                        argb(c.colour, c.opacity, c.outline, where), int(c.outline));
  }
  data += "\n\n# arrows x0,y0,x1,y1,argb\n";
  for (std::size_t i = 0; i < scene.arrows.size(); ++i) {
    const SceneArrow& a = scene.arrows[i];
    const std::string where = fmt::format("scene arrow {}", i);
    for (double v : {a.x0, a.y0, a.x1, a.y1}) require_finite(v, where);
    data += fmt::format("{},{},{},{},{}\n", num(a.x0), num(a.y0), num(a.x1), num(a.y1),
                        argb(a.colour, 1.0, false, where));
  }

  // The view and the legend as variables.
  std::vector<std::string> key_name, key_colour;
  for (std::size_t i = 0; i < scene.keys.size(); ++i) {
    argb(scene.keys[i].colour, 1.0, false, fmt::format("scene key {}", i));  // checks it
    key_name.push_back(scene.keys[i].name);
    key_colour.push_back(scene.keys[i].colour);
  }
  Variables vars;
  vars.text("title", title)
      .number("xmin", scene.x_min)
      .number("xmax", scene.x_max)
      .number("ymin", scene.y_min)
      .number("ymax", scene.y_max)
      .number("keys", double(scene.keys.size()))
      .texts("key_name", key_name)
      .texts("key_colour", key_colour);
  render("scene", vars, data, path, options);
}

}  // namespace mice::plot
