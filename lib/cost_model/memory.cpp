#include "lib/cost_model/memory.hpp"

#include <cmath>

#include "lib/error.hpp"
#include "lib/nn/json_vec.hpp"
#include "lib/rng.hpp"

namespace mice::cost {

Projection::Projection(Index input_dim, Index latent_dim, std::uint64_t seed)
    : input_dim_(input_dim), identity_(latent_dim == 0) {
  if (input_dim < 1) throw InputError("cost.projection", "input dimension must be >= 1");
  if (latent_dim < 0) throw InputError("cost.latent_dim", "must be >= 0 (0: no projection)");
  if (identity_) return;

  // Gaussian entries scaled by 1/sqrt(latent_dim), drawn from a fixed seed.
  Rng rng(seed);
  const double scale = 1.0 / std::sqrt(static_cast<double>(latent_dim));
  R_.resize(latent_dim, input_dim);
  for (Index j = 0; j < input_dim; ++j)
    for (Index i = 0; i < latent_dim; ++i) R_(i, j) = scale * normal(rng);
}

RowMat Projection::apply(const RowMat& Z) const {
  if (Z.cols() != input_dim_)
    throw InputError("cost.projection", "rows have " + std::to_string(Z.cols()) +
                                            " entries, expected " + std::to_string(input_dim_));
  if (identity_) return Z;
  return Z * R_.transpose();
}

FlashbulbMemory::FlashbulbMemory(const CostModelParams& p) : params_(p) {
  validate(p);
  entries_.reserve(static_cast<std::size_t>(p.capacity));
}

bool FlashbulbMemory::is_unsafe(double cumulative, double threshold) const {
  return cumulative > params_.store_fraction * threshold;
}

bool FlashbulbMemory::offer(const RowMat& x, const Vec& cost, double threshold) {
  if (!is_unsafe(cost.sum(), threshold)) return false;
  insert(x, cost);
  return true;
}

std::size_t FlashbulbMemory::victim() const {
  // Window: the oldest `evict_window` entries; min_cost: all; fifo: the oldest only.
  std::size_t window = entries_.size();
  if (params_.eviction == Eviction::Fifo) window = 1;
  if (params_.eviction == Eviction::Window)
    window = std::min(window, static_cast<std::size_t>(effective_evict_window(params_)));

  // Smallest cumulative cost inside the window; ties go to the older entry.
  std::size_t best = 0;
  for (std::size_t i = 1; i < window; ++i)
    if (entries_[i].cumulative < entries_[best].cumulative) best = i;
  return best;
}

Json FlashbulbMemory::to_json() const {
  Json entries = Json::array();
  for (const MemoryEntry& e : entries_)
    entries.push_back(Json{{"steps", e.x.rows()},
                           {"dim", e.x.cols()},
                           {"inserted", e.inserted},
                           {"x", nn::pack_doubles(e.x.data(), e.x.size())},
                           {"cost", nn::pack_doubles(e.cost.data(), e.cost.size())}});
  return Json{{"counter", counter_}, {"entries", entries}};
}

void FlashbulbMemory::load_json(const Json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("entries") || !j.at("entries").is_array())
    throw InputError(where, "expected {\"counter\": n, \"entries\": [...]}");
  const Json& list = j.at("entries");
  if (static_cast<std::int64_t>(list.size()) > params_.capacity)
    throw InputError(where + ".entries", "holds more entries than the capacity");
  FlashbulbMemory loaded(params_);
  loaded.counter_ = static_cast<std::uint64_t>(nn::json_to_index(j, "counter", where, 0));
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string at = where + ".entries[" + std::to_string(i) + "]";
    const Json& e = list[i];
    const Index steps = nn::json_to_index(e, "steps", at, 1);
    const Index dim = nn::json_to_index(e, "dim", at, 1);
    if (steps > (Index{1} << 24) || dim > (Index{1} << 16))
      throw InputError(at, "has an implausible size");
    if (loaded.size() > 0 && dim != loaded.dim())
      throw InputError(at + ".dim", "differs from the other entries'");
    const Vec x = nn::unpack_doubles(e, "x", at, steps * dim);
    const Vec cost = nn::unpack_doubles(e, "cost", at, steps);
    loaded.insert(Eigen::Map<const RowMat>(x.data(), steps, dim), cost);
    loaded.entries_.back().inserted =
        static_cast<std::uint64_t>(nn::json_to_index(e, "inserted", at, 0));
  }
  loaded.counter_ = static_cast<std::uint64_t>(nn::json_to_index(j, "counter", where, 0));
  *this = std::move(loaded);
}

void FlashbulbMemory::insert(const RowMat& x, const Vec& cost) {
  if (x.rows() != cost.size())
    throw InputError("cost.memory", "trajectory has " + std::to_string(x.rows()) + " steps but " +
                                        std::to_string(cost.size()) + " costs");
  if (!entries_.empty() && x.cols() != dim())
    throw InputError("cost.memory", "steps have dimension " + std::to_string(x.cols()) +
                                        ", memory holds " + std::to_string(dim()));

  // Evict first when full, keeping insertion order.
  if (size() >= params_.capacity) entries_.erase(entries_.begin() + victim());

  // Store with the eq. 4 weights of this trajectory's steps.
  MemoryEntry e;
  e.x = x;
  e.cost = cost;
  e.weight = cost.unaryExpr([this](double c) { return c > 0.0 ? 1.0 : params_.omega; });
  e.cumulative = cost.sum();
  e.inserted = counter_++;
  entries_.push_back(std::move(e));
}

}  // namespace mice::cost
