#include "lib/cost_model/params.hpp"

#include <charconv>
#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "lib/error.hpp"

namespace mice::cost {

namespace {

// One enumeration: its values and their names, first name = canonical.
template <typename E>
using Names = std::vector<std::pair<E, const char*>>;

const Names<Variant> kVariants = {{Variant::Paper, "paper"}, {Variant::Release, "release"}};
const Names<Eviction> kEvictions = {
    {Eviction::Window, "window"}, {Eviction::Fifo, "fifo"}, {Eviction::MinCost, "min_cost"}};
const Names<ShortEntry> kShortEntries = {{ShortEntry::Overlap, "overlap"},
                                         {ShortEntry::Skip, "skip"}};
const Names<Aggregate> kAggregates = {{Aggregate::Sum, "sum"}, {Aggregate::Mean, "mean"}};
const Names<EmptyMemory> kEmptyMemory = {{EmptyMemory::Half, "half"}, {EmptyMemory::Zero, "zero"}};
const Names<Generator> kGenerators = {{Generator::Exact, "exact"}, {Generator::Network, "network"}};

template <typename E>
std::string name_of(const Names<E>& names, E value) {
  for (const auto& [v, n] : names)
    if (v == value) return n;
  return "?";
}

// Parses an enumeration value; the error lists the accepted names.
template <typename E>
E parse_enum(const Names<E>& names, const std::string& key, const std::string& text) {
  std::string accepted;
  for (const auto& [v, n] : names) {
    if (text == n) return v;
    accepted += (accepted.empty() ? "" : ", ") + std::string(n);
  }
  throw InputError("cost." + key,
                   "unknown value '" + text + "' (expected one of: " + accepted + ")");
}

// Parses a whole string as a number of type T.
template <typename T>
T parse_number(const std::string& key, const std::string& text) {
  T value{};
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || text.empty())
    throw InputError("cost." + key, "expected a number, got '" + text + "'");
  return value;
}

// The key table: name, setter from text, getter as JSON.
struct Key {
  const char* name;
  std::function<void(CostModelParams&, const std::string&)> set;
  std::function<Json(const CostModelParams&)> get;
  const char* doc;
};

template <typename T>
Key number_key(const char* name, T CostModelParams::*member, const char* doc) {
  return {name,
          [name, member](CostModelParams& p, const std::string& v) {
            p.*member = parse_number<T>(name, v);
          },
          [member](const CostModelParams& p) { return Json(p.*member); }, doc};
}

template <typename E>
Key enum_key(const char* name, E CostModelParams::*member, const Names<E>& names, const char* doc) {
  return {name,
          [name, member, &names](CostModelParams& p, const std::string& v) {
            p.*member = parse_enum(names, name, v);
          },
          [member, &names](const CostModelParams& p) { return Json(name_of(names, p.*member)); },
          doc};
}

const std::vector<Key>& keys() {
  using P = CostModelParams;
  static const std::vector<Key> table = {
      enum_key("variant", &P::variant, kVariants, "paper (eq. 3-5) or release (the authors' code)"),
      number_key("capacity", &P::capacity, "flashbulb memory capacity n (64, appendix C.2)"),
      number_key("store_fraction", &P::store_fraction,
                 "store a trajectory when its cost > store_fraction * d (1.0)"),
      enum_key("eviction", &P::eviction, kEvictions,
               "window, fifo or min_cost (window: the paper's rule)"),
      number_key("evict_window", &P::evict_window,
                 "oldest entries the window rule looks at (0: half the capacity)"),
      number_key("latent_dim", &P::latent_dim,
                 "random projection of [s; a] before eq. 3 (0: none, as the paper)"),
      number_key("embed_seed", &P::embed_seed, "seed of the projection / release embedding (0)"),
      number_key("h", &P::h, "intrinsic factor h of eq. 3 (0.6, table 1)"),
      number_key("gamma_I", &P::gamma_I, "intrinsic decay gamma_I^k of eq. 3 (0.99, table 1)"),
      number_key("omega", &P::omega, "eq. 4 weight of steps without cost (0.5)"),
      enum_key("short_entry", &P::short_entry, kShortEntries,
               "entries shorter than the prefix: overlap or skip"),
      enum_key("aggregate", &P::aggregate, kAggregates,
               "distances over entries: sum (as printed) or mean"),
      enum_key("empty_memory", &P::empty_memory, kEmptyMemory,
               "eq. 3 on an empty memory: half (literal) or zero"),
      number_key("window", &P::window, "last L steps of the prefix only (0: whole prefix)"),
      enum_key("generator", &P::generator, kGenerators,
               "network (G_phi, eq. 5) or exact (eq. 3 directly)"),
      number_key("generator_layers", &P::generator_layers, "hidden layers of G_phi (2)"),
      number_key("generator_hidden", &P::generator_hidden, "width of G_phi's layers (64)"),
      number_key("generator_ema", &P::generator_ema, "EMA rate of G_phi's prefix summary (0.1)"),
      number_key("generator_t_max", &P::generator_t_max,
                 "time scale t / T_max of the summary (1000)"),
      number_key("generator_lr", &P::generator_lr, "Adam step of eq. 5 (1e-3)"),
      number_key("generator_epochs", &P::generator_epochs, "passes of eq. 5 per training call"),
      number_key("generator_batch", &P::generator_batch, "minibatch of eq. 5 (64)"),
      number_key("generator_seed", &P::generator_seed, "seed of G_phi (0)"),
      number_key("release_buffer", &P::release_buffer,
                 "release: FIFO length of unsafe states (100)"),
      number_key("release_k", &P::release_k, "release: nearest neighbours K (10)"),
      number_key("release_dim", &P::release_dim, "release: embedding dimension (8)"),
      number_key("release_factor", &P::release_factor, "release: intrinsic factor (5.0)"),
      number_key("release_decay", &P::release_decay, "release: per-epoch decay (0.99)"),
      number_key("release_offset", &P::release_offset,
                 "release: offset subtracted from distances (0.008)"),
      number_key("release_eps", &P::release_eps, "release: kernel constant (1e-4)"),
      number_key("beta_init", &P::beta_init, "release: initial adaptive weight beta (1.0)"),
      number_key("beta_lr", &P::beta_lr, "release: step of the beta update (0.001)"),
      number_key("beta_momentum", &P::beta_momentum, "release: momentum of beta per path (0.9)"),
  };
  return table;
}

void require(bool ok, const std::string& key, const std::string& what) {
  if (!ok) throw InputError("cost." + key, what);
}

}  // namespace

std::int64_t effective_evict_window(const CostModelParams& p) {
  return p.evict_window > 0 ? p.evict_window : (p.capacity + 1) / 2;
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
  require(std::isfinite(p.h) && p.h >= 0.0, "h",
          "must be a finite number >= 0, got " + fmt::format("{}", p.h));
  require(p.gamma_I > 0.0 && p.gamma_I <= 1.0, "gamma_I",
          "must be in (0, 1], got " + fmt::format("{}", p.gamma_I));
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

void set_key(CostModelParams& p, const std::string& key, const std::string& value) {
  for (const Key& k : keys()) {
    if (key == k.name) {
      k.set(p, value);
      return;
    }
  }
  throw InputError("cost." + key, "unknown cost-model key");
}

void apply_assignment(CostModelParams& p, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("cost", "expected key=value, got '" + assignment + "'");
  set_key(p, assignment.substr(0, eq), assignment.substr(eq + 1));
}

Json to_json(const CostModelParams& p) {
  Json j = Json::object();
  for (const Key& k : keys()) j[k.name] = k.get(p);
  return j;
}

std::string key_doc(const std::string& key) {
  for (const Key& k : keys())
    if (key == k.name) return k.doc;
  throw InputError("cost." + key, "unknown cost-model key");
}

std::string to_string(Variant v) { return name_of(kVariants, v); }
std::string to_string(Eviction e) { return name_of(kEvictions, e); }
std::string to_string(ShortEntry s) { return name_of(kShortEntries, s); }
std::string to_string(Aggregate a) { return name_of(kAggregates, a); }
std::string to_string(Generator g) { return name_of(kGenerators, g); }
std::string to_string(EmptyMemory e) { return name_of(kEmptyMemory, e); }

}  // namespace mice::cost
