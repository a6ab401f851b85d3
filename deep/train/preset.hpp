// Configuration presets: named sets of training keys, each value with the file and line
// it comes from (deep/train/presets/*.json, compiled into the binary). `mice train
// --preset NAME` and a sweep grid's "preset" field apply one before any other key.
#pragma once

#include <string>
#include <vector>

#include "deep/train/config.hpp"
#include "lib/json_io.hpp"

namespace mice::deep {

/// One key of a preset: its value and where that value comes from (a repository, commit,
/// file and line, or a table of the paper).
struct PresetKey {
  std::string key;
  Json value;
  std::string source;
  /// The algorithms it is for (empty: every algorithm that has the key), for a key that
  /// two families share with different meanings (target_kl: CPO's trust region, PIDLag's
  /// early stop).
  std::vector<std::string> algos;
};

/// A named configuration (docs/presets.md).
struct Preset {
  std::string name;
  std::string about;  ///< one line: what the preset reproduces
  /// The algorithms it is for (empty: all); applying it to another is an input error.
  std::vector<std::string> algos;
  std::vector<PresetKey> keys;
  std::vector<std::string> not_mapped;  ///< rows of the source no key expresses, and why
};

/// Every preset, in the order --list-presets prints them. The files are parsed and checked
/// once (every key a known training key, no key twice); a bad file is a build error's
/// kind of mistake and throws InputError naming the preset and the key.
const std::vector<Preset>& presets();

/// The preset called `name`; throws InputError naming `where` and the known presets.
const Preset& find_preset(const std::string& name, const std::string& where = "--preset");

/// "omnisafe-cpo, omnisafe-cppopid, mice-authors, mice-paper".
std::string preset_list();

/// Parses one preset document ({"name", "about", optional "algos", "keys": [{"key", "value",
/// "source", optional "algos"}], optional "not_mapped": [text, ...] for rows of the source that no
/// key expresses});
/// `where` names it in messages. Throws InputError on a missing field, a key that no
/// algorithm has, a key given twice, or a value of the wrong type for its key.
Preset parse_preset(const Json& j, const std::string& where);

/// Sets the preset's keys that belong to c.algo (a MICE key is skipped for a plain
/// algorithm, a CPO key for PIDLag, a key whose `algos` leave c.algo out) and records the
/// preset in c.preset. Throws InputError when the preset is not for c.algo.
/// Returns the keys it set, in the preset's order.
std::vector<std::string> apply_preset(TrainConfig& c, const Preset& p);

/// The --list-keys block of a preset applied to `algo`: one line per key it sets, with
/// value and source, and the keys it skips for that algorithm.
std::string describe_preset(const Preset& p, const std::string& algo);

/// Whether the preset key applies to `algo`.
bool applies_to(const PresetKey& k, const std::string& algo);

}  // namespace mice::deep
