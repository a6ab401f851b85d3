// Integer and enumeration options parsed strictly (lib/parse.hpp): CLI11's own conversion clamps
// values beyond 64 bits, so `--seed 18446744073709551616` would silently become another seed.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <map>
#include <string>
#include <type_traits>

#include "lib/error.hpp"
#include "lib/params.hpp"
#include "lib/parse.hpp"

namespace mice::app {

/// `text` as a T in [lo, hi]; a usage error (exit 2) naming `flag` otherwise.
template <typename T>
T parse_option(const std::string& text, const std::string& flag, T lo, T hi) {
  try {
    if constexpr (std::is_same_v<T, std::uint64_t>)
      return parse_uint64(text, flag, hi);
    else
      return static_cast<T>(parse_int64(text, flag, lo, hi));
  } catch (const InputError& e) {
    throw CLI::ValidationError(e.what());
  }
}

/// Adds `name` to `cmd` as an integer in [lo, hi] written into `target` (a T or a
/// std::optional<T>, set only when the option is given).
template <typename Target, typename T>
CLI::Option* add_integer(CLI::App* cmd, const std::string& name, Target& target, T lo, T hi,
                         const std::string& description) {
  const std::string flag = name.substr(0, name.find(','));
  return cmd->add_option_function<std::string>(
      name,
      [&target, flag, lo, hi](const std::string& text) {
        target = parse_option<T>(text, flag, lo, hi);
      },
      description);
}

/// Adds `name` to `cmd` as one of the names of enumeration E (lib/params.hpp), written
/// into `target`; CLI11's IsMember lists the names in --help and refuses any other (exit 2).
template <NamedEnum E>
CLI::Option* add_enum(CLI::App* cmd, const std::string& name, E& target,
                      const std::string& description) {
  return cmd
      ->add_option_function<std::string>(
          name, [&target](const std::string& text) { target = parse_enum<E>(text, ""); },
          description + " (default " + name_of(target) + ")")
      ->check(CLI::IsMember(names_of<E>()));
}

/// One flag per field of `table`, written into `target`:
/// params::flag_name of the key (gamma_I: --gamma-I), the field's doc with its live default
/// and range in --help, an enumeration's names through CLI11's IsMember. A value of the
/// wrong type or outside the field's range is a usage error (exit 2) naming the flag.
/// `short_flags` adds one-letter names (e.g. {{"states", "-S"}}). `table` must outlive `cmd`
/// (the tables are function-local statics).
template <typename S>
void add_params(CLI::App* cmd, const params::Table<S>& table, S& target,
                const std::map<std::string, std::string>& short_flags = {}) {
  for (const params::Field<S>& f : table.fields()) {
    const std::string flag = params::flag_name(f.name);
    const auto alias = short_flags.find(f.name);
    const Json value = f.get(target);
    std::string help = f.doc + " (default " +
                       (value.is_string() ? value.get<std::string>() : params::number_text(value));
    if (!f.range.unbounded()) help += ", " + f.range.text();
    help += ")";
    auto* opt = cmd->add_option_function<std::string>(
        alias == short_flags.end() ? flag : flag + "," + alias->second,
        [&f, &target, flag](const std::string& text) {
          try {
            f.assign(target, params::parse_text(f.type, text, flag), flag);
          } catch (const InputError& e) {
            throw CLI::ValidationError(e.what());
          }
        },
        help);
    opt->type_name(f.type == params::Type::kInt      ? "INT"
                   : f.type == params::Type::kDouble ? "FLOAT"
                   : f.type == params::Type::kBool   ? "BOOL"
                                                     : "TEXT");
    if (!f.choices.empty()) opt->check(CLI::IsMember(f.choices));
  }
}

}  // namespace mice::app
