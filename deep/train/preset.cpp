#include "deep/train/preset.hpp"

#include <algorithm>
#include <set>

#include <fmt/format.h>

#include "lib/error.hpp"

namespace mice::deep {

// The preset files' text, in the order of deep/train/CMakeLists.txt (generated source).
extern const char* const kPresetFiles[];
extern const char* const kPresetFileNames[];
extern const int kPresetFileCount;

namespace {

// The names of an "algos" array, each a known algorithm.
std::vector<std::string> algo_names(const Json& algos, const std::string& where) {
  if (!algos.is_array() || algos.empty())
    throw InputError(where, "expected a non-empty array of algorithm names");
  std::vector<std::string> names;
  for (std::size_t a = 0; a < algos.size(); ++a) {
    const std::string at = fmt::format("{}[{}]", where, a);
    if (!algos[a].is_string()) throw InputError(at, "expected an algorithm name");
    names.push_back(find_algorithm(algos[a].get<std::string>(), at).name);
  }
  return names;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

}  // namespace

Preset parse_preset(const Json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "expected a JSON object");
  static const std::set<std::string> fields = {"name", "about", "algos", "keys", "not_mapped"};
  for (const auto& [field, value] : j.items())
    if (!fields.count(field))
      throw InputError(where + "." + field,
                       "unknown field (known: name, about, algos, keys, not_mapped)");
  Preset p;
  p.name = json_get<std::string>(j, "name", where);
  p.about = json_get<std::string>(j, "about", where);
  if (j.contains("algos")) p.algos = algo_names(j.at("algos"), where + ".algos");
  if (!j.contains("keys") || !j.at("keys").is_array())
    throw InputError(where + ".keys", "expected an array of {key, value, source}");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < j.at("keys").size(); ++i) {
    const Json& k = j.at("keys")[i];
    const std::string at = fmt::format("{}.keys[{}]", where, i);
    if (!k.is_object() || !k.contains("value"))
      throw InputError(at, "expected an object with key, value and source");
    PresetKey key{json_get<std::string>(k, "key", at),
                  k.at("value"),
                  json_get<std::string>(k, "source", at),
                  {}};
    if (!is_known_key(key.key)) throw InputError(at + ".key", "'" + key.key + "' is not a key");
    if (k.contains("algos")) {
      key.algos = algo_names(k.at("algos"), at + ".algos");
      for (const std::string& name : key.algos)
        if (!is_key_of(name, key.key))
          throw InputError(at + ".algos", "'" + name + "' has no key " + key.key);
    }
    if (key.source.empty()) throw InputError(at + ".source", "must say where the value is from");
    if (!seen.insert(key.key).second)
      throw InputError(at + ".key", "'" + key.key + "' is given twice");
    // The value must be one the key accepts, for some algorithm that has the key.
    bool accepted = false;
    std::string why;
    for (const AlgorithmInfo& info : algorithms()) {
      if (!applies_to(key, info.name)) continue;
      TrainConfig c = TrainConfig::for_algorithm(info.name);
      try {
        apply_json(c, Json{{key.key, key.value}}, at);
        accepted = true;
        break;
      } catch (const InputError& e) {
        why = e.what();
      }
    }
    if (!accepted) throw InputError(at + ".value", why);
    p.keys.push_back(std::move(key));
  }
  if (j.contains("not_mapped")) {
    const Json& n = j.at("not_mapped");
    if (!n.is_array()) throw InputError(where + ".not_mapped", "expected an array of text");
    for (std::size_t i = 0; i < n.size(); ++i) {
      if (!n[i].is_string())
        throw InputError(fmt::format("{}.not_mapped[{}]", where, i), "expected text");
      p.not_mapped.push_back(n[i].get<std::string>());
    }
  }
  return p;
}

const std::vector<Preset>& presets() {
  static const std::vector<Preset> all = [] {
    std::vector<Preset> v;
    std::set<std::string> names;
    for (int i = 0; i < kPresetFileCount; ++i) {
      const std::string where = std::string("preset file ") + kPresetFileNames[i];
      Json j;
      try {
        j = Json::parse(kPresetFiles[i]);
      } catch (const Json::parse_error& e) {
        throw InputError(where, e.what());
      }
      Preset p = parse_preset(j, where);
      if (!names.insert(p.name).second) throw InputError(where, "a second preset " + p.name);
      v.push_back(std::move(p));
    }
    return v;
  }();
  return all;
}

std::string preset_list() {
  std::string out;
  for (const Preset& p : presets()) out += (out.empty() ? "" : ", ") + p.name;
  return out;
}

const Preset& find_preset(const std::string& name, const std::string& where) {
  for (const Preset& p : presets())
    if (p.name == name) return p;
  throw InputError(where, "unknown preset '" + name + "' (known: " + preset_list() + ")");
}

bool applies_to(const PresetKey& k, const std::string& algo) {
  if (!is_key_of(algo, k.key)) return false;
  return k.algos.empty() || contains(k.algos, algo);
}

std::vector<std::string> apply_preset(TrainConfig& c, const Preset& p) {
  if (!p.algos.empty() && !contains(p.algos, c.algo)) {
    std::string names;
    for (const std::string& a : p.algos) names += (names.empty() ? "" : ", ") + a;
    throw InputError("--preset", "preset " + p.name + " is for " + names + ", not " + c.algo);
  }
  std::vector<std::string> set;
  for (const PresetKey& k : p.keys) {
    if (!applies_to(k, c.algo)) continue;
    apply_json(c, Json{{k.key, k.value}}, "preset " + p.name);
    set.push_back(k.key);
  }
  c.preset = p.name;
  return set;
}

std::string describe_preset(const Preset& p, const std::string& algo) {
  std::string out = fmt::format("preset {} ({}) sets for {}:\n", p.name, p.about, algo);
  std::string skipped;
  for (const PresetKey& k : p.keys) {
    if (!applies_to(k, algo)) {
      skipped += (skipped.empty() ? "" : ", ") + k.key;
      continue;
    }
    out += fmt::format("  {:<28} {:<10} {}\n", k.key, k.value.dump(), k.source);
  }
  if (!skipped.empty()) out += "  not for " + algo + ", skipped: " + skipped + "\n";
  for (const std::string& n : p.not_mapped) out += "  not mapped: " + n + "\n";
  return out;
}

}  // namespace mice::deep
