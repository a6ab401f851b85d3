#include "lib/cost_model/params.hpp"

#include <cmath>

#include <fmt/format.h>

#include "lib/error.hpp"

namespace mice::cost {

namespace {

using P = CostModelParams;

// The key table: every field once, its default read from CostModelParams{}.
params::Table<P> make_table() {
  using params::Range;
  params::Table<P> t;
  t.add("variant", &P::variant, "paper (eq. 3-5) or release (the authors' code)")
      .add("capacity", &P::capacity, "flashbulb memory capacity n (appendix C.2)")
      .in(Range::closed(1, 1e6))
      .add("store_fraction", &P::store_fraction,
           "store a trajectory when its cost > store_fraction * d")
      .in(Range::at_least(0))
      .add("eviction", &P::eviction, "which entry leaves a full memory (window: the paper's rule)")
      .add("evict_window", &P::evict_window,
           "oldest entries the window rule looks at (0: half the capacity)")
      .in(Range::closed(0, 1e6))
      .add("latent_dim", &P::latent_dim,
           "random projection of [s; a] before eq. 3 (0: none, as the paper)")
      .in(Range::closed(0, 1e5))
      .add("embed_seed", &P::embed_seed, "seed of the projection / release embedding")
      .embed("", decay_table(), [](P& p) -> IntrinsicDecay& { return p; })
      .add("omega", &P::omega, "eq. 4 weight of steps without cost")
      .in(Range::closed(0, 1))
      .add("short_entry", &P::short_entry, "entries shorter than the prefix")
      .add("aggregate", &P::aggregate, "distances over entries: sum (as printed) or mean")
      .add("empty_memory", &P::empty_memory,
           "eq. 3 on an empty memory: zero (the authors' code) or half (literal)")
      .add("reading", &P::reading,
           "eq. 3's distance: printed (whole-prefix l2) or proximity (a kernel per entry)")
      .add("proximity_scale", &P::proximity_scale, "proximity: kernel width sigma")
      .in(Range::above(0))
      .add("proximity_window", &P::proximity_window, "proximity: steps averaged per entry")
      .in(Range::closed(1, 1e6))
      .add("window", &P::window, "last L steps of the prefix only (0: whole prefix)")
      .in(Range::at_least(0))
      .add("generator", &P::generator, "network (G_phi, eq. 5) or exact (eq. 3 directly)")
      .add("generator_layers", &P::generator_layers, "hidden layers of G_phi")
      .in(Range::closed(1, 100))
      .add("generator_hidden", &P::generator_hidden, "width of G_phi's layers")
      .in(Range::closed(1, 1e5))
      .add("generator_ema", &P::generator_ema, "EMA rate of G_phi's prefix summary")
      .in(Range::open_closed(0, 1))
      .add("generator_t_max", &P::generator_t_max, "time scale t / T_max of the summary")
      .in(Range::above(0))
      .add("generator_lr", &P::generator_lr, "Adam step of eq. 5")
      .in(Range::above(0))
      .add("generator_epochs", &P::generator_epochs, "passes of eq. 5 per training call")
      .in(Range::closed(1, 1e6))
      .add("generator_batch", &P::generator_batch, "minibatch of eq. 5")
      .in(Range::closed(1, 1e6))
      .add("generator_seed", &P::generator_seed, "seed of G_phi")
      .add("release_buffer", &P::release_buffer, "release: FIFO length of unsafe states")
      .in(Range::closed(1, 1e7))
      .add("release_k", &P::release_k, "release: nearest neighbours K")
      .in(Range::at_least(1))
      .add("release_dim", &P::release_dim, "release: embedding dimension")
      .in(Range::closed(1, 1e5))
      .add("release_factor", &P::release_factor, "release: intrinsic factor")
      .in(Range::at_least(0))
      .add("release_decay", &P::release_decay, "release: per-epoch decay")
      .in(Range::open_closed(0, 1))
      .add("release_offset", &P::release_offset, "release: offset subtracted from distances")
      .in(Range::at_least(0))
      .add("release_eps", &P::release_eps, "release: kernel constant")
      .in(Range::above(0))
      .add("beta_init", &P::beta_init, "release: initial adaptive weight beta")
      .add("beta_lr", &P::beta_lr, "release: step of the beta update")
      .in(Range::at_least(0))
      .add("beta_momentum", &P::beta_momentum, "release: momentum of beta per path")
      .in(Range::closed(0, 1));
  return t;
}

void require(bool ok, const std::string& key, const std::string& what) {
  if (!ok) throw InputError("cost." + key, what);
}

}  // namespace

std::int64_t effective_evict_window(const CostModelParams& p) {
  return p.evict_window > 0 ? p.evict_window : (p.capacity + 1) / 2;
}

const params::Table<IntrinsicDecay>& decay_table() {
  static const params::Table<IntrinsicDecay> table = [] {
    params::Table<IntrinsicDecay> t;
    t.add("h", &IntrinsicDecay::h, "intrinsic factor h of eq. 3 (table 1)")
        .in(params::Range::at_least(0))
        .add("gamma_I", &IntrinsicDecay::gamma_I, "intrinsic decay gamma_I^k of eq. 3 (table 1)")
        .in(params::Range::open_closed(0, 1));
    return t;
  }();
  return table;
}

void validate(const IntrinsicDecay& d, const std::string& h_key, const std::string& gamma_key) {
  decay_table().check(d, [&](const std::string& key) { return key == "h" ? h_key : gamma_key; });
}

void validate(const CostModelParams& p) {
  param_table().check(p, [](const std::string& key) { return "cost." + key; });
  require(p.evict_window <= p.capacity, "evict_window",
          "must be in [0, capacity] (0: half the capacity)");
  require(p.release_k <= p.release_buffer, "release_k", "must be in [1, release_buffer]");
  require(std::isfinite(p.beta_init), "beta_init", "must be finite");
}

const params::Table<CostModelParams>& param_table() {
  static const params::Table<CostModelParams> table = make_table();
  return table;
}

void set_key(CostModelParams& p, const std::string& key, const std::string& value) {
  param_table().set_text(p, key, value, "cost", "the cost model");
}

void apply_assignment(CostModelParams& p, const std::string& assignment) {
  try {
    param_table().apply_assignment(p, assignment, "the cost model");
  } catch (const InputError& e) {
    throw InputError("--cost", e.what());
  }
}

Json to_json(const CostModelParams& p) { return param_table().to_json(p); }

}  // namespace mice::cost
