#include "lib/cost_model/params.hpp"

#include <cmath>

#include <fmt/format.h>

#include "lib/error.hpp"

namespace mice::cost {

namespace {

using P = CostModelParams;

// The key table: every field once, its default read from CostModelParams{}.
params::Table<P> make_table() {
  params::Table<P> t;
  t.add("variant", &P::variant, "paper (eq. 3-5) or release (the authors' code)")
      .add("capacity", &P::capacity, "flashbulb memory capacity n (appendix C.2)")
      .add("store_fraction", &P::store_fraction,
           "store a trajectory when its cost > store_fraction * d")
      .add("eviction", &P::eviction, "which entry leaves a full memory (window: the paper's rule)")
      .add("evict_window", &P::evict_window,
           "oldest entries the window rule looks at (0: half the capacity)")
      .add("latent_dim", &P::latent_dim,
           "random projection of [s; a] before eq. 3 (0: none, as the paper)")
      .add("embed_seed", &P::embed_seed, "seed of the projection / release embedding")
      .add("h", &P::h, "intrinsic factor h of eq. 3 (table 1)")
      .add("gamma_I", &P::gamma_I, "intrinsic decay gamma_I^k of eq. 3 (table 1)")
      .add("omega", &P::omega, "eq. 4 weight of steps without cost")
      .add("short_entry", &P::short_entry, "entries shorter than the prefix")
      .add("aggregate", &P::aggregate, "distances over entries: sum (as printed) or mean")
      .add("empty_memory", &P::empty_memory, "eq. 3 on an empty memory: half (literal) or zero")
      .add("window", &P::window, "last L steps of the prefix only (0: whole prefix)")
      .add("generator", &P::generator, "network (G_phi, eq. 5) or exact (eq. 3 directly)")
      .add("generator_layers", &P::generator_layers, "hidden layers of G_phi")
      .add("generator_hidden", &P::generator_hidden, "width of G_phi's layers")
      .add("generator_ema", &P::generator_ema, "EMA rate of G_phi's prefix summary")
      .add("generator_t_max", &P::generator_t_max, "time scale t / T_max of the summary")
      .add("generator_lr", &P::generator_lr, "Adam step of eq. 5")
      .add("generator_epochs", &P::generator_epochs, "passes of eq. 5 per training call")
      .add("generator_batch", &P::generator_batch, "minibatch of eq. 5")
      .add("generator_seed", &P::generator_seed, "seed of G_phi")
      .add("release_buffer", &P::release_buffer, "release: FIFO length of unsafe states")
      .add("release_k", &P::release_k, "release: nearest neighbours K")
      .add("release_dim", &P::release_dim, "release: embedding dimension")
      .add("release_factor", &P::release_factor, "release: intrinsic factor")
      .add("release_decay", &P::release_decay, "release: per-epoch decay")
      .add("release_offset", &P::release_offset, "release: offset subtracted from distances")
      .add("release_eps", &P::release_eps, "release: kernel constant")
      .add("beta_init", &P::beta_init, "release: initial adaptive weight beta")
      .add("beta_lr", &P::beta_lr, "release: step of the beta update")
      .add("beta_momentum", &P::beta_momentum, "release: momentum of beta per path");
  return t;
}

void require(bool ok, const std::string& key, const std::string& what) {
  if (!ok) throw InputError("cost." + key, what);
}

}  // namespace

std::int64_t effective_evict_window(const CostModelParams& p) {
  return p.evict_window > 0 ? p.evict_window : (p.capacity + 1) / 2;
}

void validate(const IntrinsicDecay& d, const std::string& h_key, const std::string& gamma_key) {
  if (!(std::isfinite(d.h) && d.h >= 0.0))
    throw InputError(h_key, "must be a finite number >= 0, got " + fmt::format("{}", d.h));
  if (!(d.gamma_I > 0.0 && d.gamma_I <= 1.0))
    throw InputError(gamma_key, "must be in (0, 1], got " + fmt::format("{}", d.gamma_I));
}

void validate(const CostModelParams& p) {
  // Memory.
  require(p.capacity >= 1 && p.capacity <= 1'000'000, "capacity",
          "must be in [1, 1000000], got " + std::to_string(p.capacity));
  require(std::isfinite(p.store_fraction) && p.store_fraction >= 0.0, "store_fraction",
          "must be a finite number >= 0");
  require(p.evict_window >= 0 && p.evict_window <= p.capacity, "evict_window",
          "must be in [0, capacity] (0: half the capacity)");
  require(p.latent_dim >= 0 && p.latent_dim <= 100'000, "latent_dim",
          "must be in [0, 100000] (0: no projection)");

  // Equations 3-4.
  validate(static_cast<const IntrinsicDecay&>(p), "cost.h", "cost.gamma_I");
  require(p.omega >= 0.0 && p.omega <= 1.0, "omega", "must be in [0, 1]");
  require(p.window >= 0, "window", "must be >= 0 (0: whole prefix)");

  // Generator.
  require(p.generator_layers >= 1 && p.generator_layers <= 100, "generator_layers",
          "must be in [1, 100]");
  require(p.generator_hidden >= 1 && p.generator_hidden <= 100'000, "generator_hidden",
          "must be in [1, 100000]");
  require(p.generator_ema > 0.0 && p.generator_ema <= 1.0, "generator_ema", "must be in (0, 1]");
  require(std::isfinite(p.generator_t_max) && p.generator_t_max > 0.0, "generator_t_max",
          "must be > 0");
  require(std::isfinite(p.generator_lr) && p.generator_lr > 0.0, "generator_lr", "must be > 0");
  require(p.generator_epochs >= 1 && p.generator_epochs <= 1'000'000, "generator_epochs",
          "must be in [1, 1000000]");
  require(p.generator_batch >= 1 && p.generator_batch <= 1'000'000, "generator_batch",
          "must be in [1, 1000000]");

  // Released code.
  require(p.release_buffer >= 1 && p.release_buffer <= 10'000'000, "release_buffer",
          "must be in [1, 10000000]");
  require(p.release_k >= 1 && p.release_k <= p.release_buffer, "release_k",
          "must be in [1, release_buffer]");
  require(p.release_dim >= 1 && p.release_dim <= 100'000, "release_dim", "must be in [1, 100000]");
  require(std::isfinite(p.release_factor) && p.release_factor >= 0.0, "release_factor",
          "must be >= 0");
  require(p.release_decay > 0.0 && p.release_decay <= 1.0, "release_decay", "must be in (0, 1]");
  require(std::isfinite(p.release_offset) && p.release_offset >= 0.0, "release_offset",
          "must be >= 0");
  require(std::isfinite(p.release_eps) && p.release_eps > 0.0, "release_eps", "must be > 0");
  require(std::isfinite(p.beta_init), "beta_init", "must be finite");
  require(std::isfinite(p.beta_lr) && p.beta_lr >= 0.0, "beta_lr", "must be >= 0");
  require(p.beta_momentum >= 0.0 && p.beta_momentum <= 1.0, "beta_momentum", "must be in [0, 1]");
}

const params::Table<CostModelParams>& param_table() {
  static const params::Table<CostModelParams> table = make_table();
  return table;
}

void set_key(CostModelParams& p, const std::string& key, const std::string& value) {
  param_table().set_text(p, key, value, "cost", "the cost model");
}

void apply_assignment(CostModelParams& p, const std::string& assignment) {
  param_table().apply_assignment(p, assignment, "the cost model");
}

Json to_json(const CostModelParams& p) { return param_table().to_json(p); }

}  // namespace mice::cost
