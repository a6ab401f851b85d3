#include "deep/algos/episode_window.hpp"

#include "lib/error.hpp"

namespace mice::deep {

// Replaces the window with the episodes of a checkpoint, oldest first.
void EpisodeWindow::from_json(const Json& j, const std::string& where) {
  if (!j.is_array() || j.size() > ring_.size())
    throw InputError(where, "must be an array of at most " + std::to_string(ring_.size()) +
                                " [return, cost, length] triples");
  next_ = count_ = 0;
  for (std::size_t k = 0; k < j.size(); ++k) {
    const Json& e = j[k];
    if (!e.is_array() || e.size() != 3 || !e[0].is_number() || !e[1].is_number() ||
        !e[2].is_number())
      throw InputError(where + "[" + std::to_string(k) + "]", "must be [return, cost, length]");
    push({e[0].get<double>(), e[1].get<double>(), e[2].get<double>()});
  }
}

}  // namespace mice::deep
