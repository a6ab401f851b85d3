// The one list of the on-policy algorithms `mice train` runs, and what each one decides:
// its update, its parameter keys, its KL reduction, its critic settings and whether the
// MICE cost model shapes its cost signal.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "deep/algos/common.hpp"
#include "deep/algos/cpo.hpp"
#include "deep/algos/pidlag.hpp"
#include "deep/nets/gaussian_policy.hpp"

namespace mice::deep {

/// Which update an algorithm takes (and so which parameter struct and keys it reads).
enum class Family {
  kCpo,     ///< CPO's trust-region step (deep/algos/cpo.hpp)
  kPidLag,  ///< PPO with a PID-controlled Lagrange multiplier (deep/algos/pidlag.hpp)
};

/// One registered algorithm. Adding one is a line in registry.cpp (and, for a new update,
/// a file pair implementing Algorithm).
struct AlgorithmInfo {
  const char* name;         ///< --algo value
  Family family;            ///< its update and keys
  bool mice;                ///< the MICE cost model runs (deep/algos/mice.hpp)
  KlReduction kl;           ///< KL of its trust region / early stop
  double critic_lr;         ///< default Adam lr of both critics
  const char* critic_note;  ///< where that default comes from
  const char* summary;      ///< one line for --help
};

/// Every algorithm, in the order --help lists them.
const std::vector<AlgorithmInfo>& algorithms();

/// The algorithm called `name`; throws InputError naming `where` and the known names.
const AlgorithmInfo& find_algorithm(const std::string& name, const std::string& where = "--algo");

/// The algorithm a MICE algorithm builds on (same family, no cost model): cpo for
/// mice-cpo; nullptr for an algorithm that is not a MICE one.
const AlgorithmInfo* base_algorithm(const AlgorithmInfo& info);

/// "cpo, pidlag, mice-cpo, mice-pidlag".
std::string algorithm_list();

/// The update of `info` with its family's parameters.
std::unique_ptr<Algorithm> make_algorithm(const AlgorithmInfo& info, const CpoParams& cpo,
                                          const PidLagParams& pidlag);

}  // namespace mice::deep
