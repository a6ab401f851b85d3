// The window of the last completed episodes whose mean OmniSafe logs as Metrics/EpRet,
// Metrics/EpCost and Metrics/EpLen, and from which CPO and PIDLag read J_C.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "lib/json_io.hpp"
#include "lib/types.hpp"

namespace mice::deep {

/// One finished episode: undiscounted sums of the original reward and cost, and length.
struct Episode {
  double ret = 0.0;   ///< sum of rewards
  double cost = 0.0;  ///< sum of costs
  double len = 0.0;   ///< number of steps
};

/// A ring of the last `capacity` episodes (docs/parity.md 1.1: window_lens = 100,
/// never cleared between epochs). Storage is allocated once.
class EpisodeWindow {
 public:
  explicit EpisodeWindow(std::size_t capacity = 100) : ring_(capacity) {}

  /// Adds an episode, dropping the oldest when full.
  void push(const Episode& e) {
    ring_[next_] = e;
    next_ = (next_ + 1) % ring_.size();
    if (count_ < ring_.size()) ++count_;
  }
  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  std::size_t capacity() const { return ring_.size(); }

  /// Mean of the window, summed oldest to newest (a fixed order, so the same episodes
  /// give the same bits); NaN fields when empty (as OmniSafe logs an empty window).
  Episode mean() const {
    Episode m;
    if (count_ == 0) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      return {nan, nan, nan};
    }
    const std::size_t first = (next_ + ring_.size() - count_) % ring_.size();
    for (std::size_t k = 0; k < count_; ++k) {
      const Episode& e = ring_[(first + k) % ring_.size()];
      m.ret += e.ret;
      m.cost += e.cost;
      m.len += e.len;
    }
    const double n = static_cast<double>(count_);
    return {m.ret / n, m.cost / n, m.len / n};
  }

  /// The episodes oldest first, as [[ret, cost, len], ...].
  Json to_json() const {
    Json out = Json::array();
    const std::size_t first = (next_ + ring_.size() - count_) % ring_.size();
    for (std::size_t k = 0; k < count_; ++k) {
      const Episode& e = ring_[(first + k) % ring_.size()];
      out.push_back({e.ret, e.cost, e.len});
    }
    return out;
  }
  /// Replaces the contents with what to_json wrote (at most capacity() episodes).
  void from_json(const Json& j, const std::string& where);

 private:
  std::vector<Episode> ring_;
  std::size_t next_ = 0, count_ = 0;
};

}  // namespace mice::deep
