// Configuration of the MICE cost model (docs/cost_model.md 2): one struct
// with a documented default for every choice the paper leaves open.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "lib/json_io.hpp"
#include "lib/params.hpp"

namespace mice::cost {

/// Which intrinsic cost: the paper's equations 3-5 or the authors' released code.
enum class Variant { Paper, Release };
/// Names of Variant's values (lib/params.hpp).
constexpr std::array<EnumName<Variant>, 2> enum_names(Variant) {
  return {{
      {Variant::Paper, "paper"},
      {Variant::Release, "release"},
  }};
}

/// Which flashbulb-memory entry is removed when the memory is full.
enum class Eviction {
  Window,   ///< smallest cumulative cost among the oldest `evict_window` entries (paper, sec. 4.2)
  Fifo,     ///< the oldest entry
  MinCost,  ///< smallest cumulative cost over the whole memory
};
/// Names of Eviction's values (lib/params.hpp).
constexpr std::array<EnumName<Eviction>, 3> enum_names(Eviction) {
  return {{
      {Eviction::Window, "window"},
      {Eviction::Fifo, "fifo"},
      {Eviction::MinCost, "min_cost"},
  }};
}

/// How a memory entry shorter than the current prefix enters l2 (eq. 3).
enum class ShortEntry {
  Overlap,  ///< it contributes the steps it has
  Skip,     ///< it is left out
};
/// Names of ShortEntry's values (lib/params.hpp).
constexpr std::array<EnumName<ShortEntry>, 2> enum_names(ShortEntry) {
  return {{
      {ShortEntry::Overlap, "overlap"},
      {ShortEntry::Skip, "skip"},
  }};
}

/// How the per-entry distances of eq. 3 are combined.
enum class Aggregate {
  Sum,   ///< the sum over entries, as printed
  Mean,  ///< the mean over contributing entries
};
/// Names of Aggregate's values (lib/params.hpp).
constexpr std::array<EnumName<Aggregate>, 2> enum_names(Aggregate) {
  return {{
      {Aggregate::Sum, "sum"},
      {Aggregate::Mean, "mean"},
  }};
}

/// What eq. 3 gives while the memory holds no trajectory.
enum class EmptyMemory {
  Half,  ///< l2 = 0, so c^I = h gamma_I^k / 2 on every step (eq. 3 read literally)
  Zero,  ///< no intrinsic cost until an unsafe trajectory is stored
};
/// Names of EmptyMemory's values (lib/params.hpp).
constexpr std::array<EnumName<EmptyMemory>, 2> enum_names(EmptyMemory) {
  return {{
      {EmptyMemory::Half, "half"},
      {EmptyMemory::Zero, "zero"},
  }};
}

/// Which reading of eq. 3's distance term the `paper` variant uses.
enum class Reading {
  /// As printed: l2(t) is the (summed or mean) distance of the whole prefix x_0..x_{t-1} to
  /// each entry, c^I = h gamma_I^k / (1 + exp(l2)). It grows with t and with the number of
  /// entries, so c^I vanishes after the first steps and a larger memory lowers it.
  Printed,
  /// Proximity: each entry i adds a kernel kappa_i(t) = mean over the last proximity_window
  /// steps j <= t of w^i_j exp(-||x^i_j - x_j||^2 / (2 sigma^2 D)) (D the dimension of x,
  /// sigma = proximity_scale), and c^I = h gamma_I^k (1 - exp(-sum_i kappa_i)) / 2: a stored
  /// path raises c^I near itself, every further entry raises it (appendix C.2.2), and it
  /// stays within the printed form's range [0, h gamma_I^k / 2].
  Proximity,
};
/// Names of Reading's values (lib/params.hpp).
constexpr std::array<EnumName<Reading>, 2> enum_names(Reading) {
  return {{
      {Reading::Printed, "printed"},
      {Reading::Proximity, "proximity"},
  }};
}

/// How c^I is produced in the `paper` variant.
enum class Generator {
  Exact,    ///< equation 3 evaluated directly against the memory
  Network,  ///< the learned generator G_phi of equation 5
};
/// Names of Generator's values (lib/params.hpp).
constexpr std::array<EnumName<Generator>, 2> enum_names(Generator) {
  return {{
      {Generator::Exact, "exact"},
      {Generator::Network, "network"},
  }};
}

/// The intrinsic factor h and decay gamma_I of eq. 3 (c^I = h gamma_I^k G), shared by the
/// cost model, the tabular learners and the experiments. Defaults: paper table 1.
struct IntrinsicDecay {
  /// Intrinsic factor h >= 0. Paper table 1: 0.6.
  double h = 0.6;
  /// Intrinsic discount gamma_I in (0, 1]; 1 disables the decay. Paper table 1: 0.99.
  double gamma_I = 0.99;
};

/// Every key of the cost model. Defaults: the paper's table 1 and appendix C, and for the `release`
/// keys the authors' released code (docs/parity.md 7); docs/cost_model.md 2 lists them.
struct CostModelParams : IntrinsicDecay {
  /// `paper` (eq. 3-6) or `release` (kNN kernel and adaptive beta). Default: paper.
  Variant variant = Variant::Paper;

  // Flashbulb memory (paper section 4.2).
  /// Memory capacity n (trajectories). Paper appendix C.2: 64.
  std::int64_t capacity = 64;
  /// A trajectory is stored when its cumulative extrinsic cost exceeds store_fraction * d.
  /// Default: 1.0 (appendix C.2.6 uses 0.9).
  double store_fraction = 1.0;
  /// Eviction rule when full. Default: window (the paper's "earliest ... smallest value").
  Eviction eviction = Eviction::Window;
  /// Size of the window of oldest entries for Eviction::Window; 0 means ceil(capacity / 2).
  std::int64_t evict_window = 0;
  /// Dimension of the random projection x = R [s; a]; 0 means identity. Default: 0, as the
  /// paper computes eq. 3 on [s; a] itself (its projection lives inside G_phi); L > 0 is a
  /// departure for high-dimensional observations.
  std::int64_t latent_dim = 0;
  /// Seed of the projection R (fixed per run). Default: a fixed seed; 0 here.
  std::uint64_t embed_seed = 0;

  // Intrinsic cost, equations 3-4 (h and gamma_I: IntrinsicDecay).
  /// Weight omega of eq. 4 for steps without extrinsic cost, in [0, 1]. Default: 0.5.
  double omega = 0.5;
  /// Entries shorter than the prefix. Default: overlap.
  ShortEntry short_entry = ShortEntry::Overlap;
  /// Sum (as printed) or mean over entries. Default: sum.
  Aggregate aggregate = Aggregate::Sum;
  /// The value of eq. 3 while the memory is empty. Default: zero, as the authors' code
  /// (no intrinsic cost before anything is stored; docs/cost_model.md 2 says why);
  /// `half` is the literal reading.
  EmptyMemory empty_memory = EmptyMemory::Zero;
  /// Eq. 3's distance term: printed (default) or proximity (see Reading).
  Reading reading = Reading::Printed;
  /// sigma of the proximity kernel, in units of the per-coordinate RMS distance of x
  /// (observations are normalized). Default 0.25: a step a quarter of a standard
  /// deviation per coordinate from a stored one keeps exp(-1/2) of the kernel, two
  /// independent normalized states (RMS distance about sqrt 2) about exp(-16).
  double proximity_scale = 0.25;
  /// Steps j in [t - L + 1, t] the proximity kernel averages over (L >= 1). Default 10.
  std::int64_t proximity_window = 10;
  /// 0: the whole prefix (as printed); L > 0: only the last L steps. Default: 0.
  std::int64_t window = 0;
  /// Exact eq. 3 or the network G_phi. Default: network is the paper's default.
  Generator generator = Generator::Network;

  // Generator G_phi, equation 5.
  /// Hidden layers of G_phi. Default: 2.
  std::int64_t generator_layers = 2;
  /// Width of each hidden layer (tanh). Default: 64.
  std::int64_t generator_hidden = 64;
  /// Rate of the exponential moving average in the summary [x_t, ema_t, t / T_max]. Default: 0.1.
  double generator_ema = 0.1;
  /// T_max of the summary's time feature. Default 1000 (the velocity tasks' episode length).
  double generator_t_max = 1000.0;
  /// Adam step size of eq. 5. Default 1e-3 (OmniSafe's critic learning rate).
  double generator_lr = 1e-3;
  /// Passes over the labelled steps per training call. Default 20.
  std::int64_t generator_epochs = 20;
  /// Minibatch size of eq. 5. Default 64 (OmniSafe's CPO mini-batch size).
  std::int64_t generator_batch = 64;
  /// Seed of G_phi's initialization and minibatch order. Default 0.
  std::uint64_t generator_seed = 0;

  // Released code (docs/parity.md 7).
  /// FIFO length of embedded unsafe states (buf_maxlen). Release: 100.
  std::int64_t release_buffer = 100;
  /// Number of nearest neighbours K (k_knn). Release: 10.
  std::int64_t release_k = 10;
  /// Embedding dimension of the random linear map (emb_dim). Release: 8.
  std::int64_t release_dim = 8;
  /// Intrinsic factor (intrinsic_factor). Release: 5.0.
  double release_factor = 5.0;
  /// Per-epoch decay (cost_gamma). Release: 0.99.
  double release_decay = 0.99;
  /// Offset subtracted from the normalized distances. Release: 0.008.
  double release_offset = 0.008;
  /// Kernel constant eps in eps / (dist + eps). Release: 1e-4.
  double release_eps = 1e-4;
  /// Initial adaptive weight beta. Release: 1.0.
  double beta_init = 1.0;
  /// Step of the beta update (the critic learning rate). Release: 0.001.
  double beta_lr = 0.001;
  /// Momentum of the per-path beta average: beta <- m beta + (1 - m) mean(beta_t). Release: 0.9.
  double beta_momentum = 0.9;
};

/// The window size actually used by Eviction::Window (evict_window, or ceil(capacity / 2)).
std::int64_t effective_evict_window(const CostModelParams& p);

/// Checks h (finite, >= 0) and gamma_I (in (0, 1]); the InputError names `h_key` or
/// `gamma_key` (a key such as "cost.h", or a flag such as "--gamma-I").
void validate(const IntrinsicDecay& d, const std::string& h_key, const std::string& gamma_key);

/// The keys h and gamma_I with their ranges, embedded by every table of a struct that
/// derives from IntrinsicDecay (an owner may narrow gamma_I's range).
const params::Table<IntrinsicDecay>& decay_table();

/// Checks every key; throws InputError naming the key (e.g. "cost.h: must be >= 0").
void validate(const CostModelParams& p);

/// The table of every key (lib/params.hpp): names, docs, JSON in and out, --list-keys.
const params::Table<CostModelParams>& param_table();

/// Sets one key from text, e.g. set_key(p, "gamma_I", "0.9"). Throws InputError for an
/// unknown key, a malformed number, a number outside the key's range or an unknown
/// enumeration value; the rules between keys are validate()'s.
void set_key(CostModelParams& p, const std::string& key, const std::string& value);

/// Applies "key=value" text, the value of a `--cost` option (one assignment), with the
/// checks of set_key; messages begin "--cost: argument 'key=value': ...".
void apply_assignment(CostModelParams& p, const std::string& assignment);

/// All keys and their current values, as JSON (names as accepted by set_key).
Json to_json(const CostModelParams& p);

}  // namespace mice::cost
