// A terminal progress bar with rate and ETA, for long jobs.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace mice {

/// Draws `label [#####.....] done/total  rate unit/s  ETA mm:ss  extra` on stderr,
/// redrawn in place at most every `min_interval` seconds. Draws nothing when
/// stderr is not a terminal unless `force` is set (so logs stay clean).
class ProgressBar {
 public:
  ProgressBar(std::string label, std::int64_t total, std::string unit = "steps",
              bool force = false);

  /// Records that `done` units are finished; `extra` is appended (e.g. "EpRet 12.3").
  void update(std::int64_t done, const std::string& extra = "");

  /// Draws the final state and ends the line.
  void finish(const std::string& extra = "");

 private:
  void draw(std::int64_t done, const std::string& extra);

  std::string label_, unit_;
  std::int64_t total_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace mice
