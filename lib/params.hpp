// One mechanism for every parameter struct of the project: enumerations are named once,
// next to their enum, and each struct lists its fields once in a params::Table (name,
// member, doc; the default is the struct's own initializer, read back live). The table
// turns the struct into JSON and back, sets fields from key=value text, checks each
// number against its range, prints --list-keys, and gives the command line (apps/
// options.hpp add_params) one flag per field with the names of an enumeration's values.
//
// Adding a key to a struct is one line in its table, e.g.
//   .add("clip", &PidLagParams::clip, "PPO ratio clip").in(Range::above(0))
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "lib/error.hpp"
#include "lib/json_io.hpp"

namespace mice {

// ---- Enumerations named once -------------------------------------------------------

/// One value of an enumeration and its name in config files and on the command line.
template <typename E>
struct EnumName {
  E value;
  const char* name;
};

/// An enumeration whose names are given by a function `enum_names(E)` declared next to
/// the enum (found by argument-dependent lookup) that returns a std::array of
/// EnumName<E>, the first name of a value being the one written out:
///   constexpr std::array<EnumName<Clock>, 2> enum_names(Clock) {
///     return {{{Clock::kPair, "pair"}, {Clock::kGlobal, "global"}}};
///   }
template <typename E>
concept NamedEnum = std::is_enum_v<E> && requires(E e) {
  enum_names(e);
};

/// The name of `value` ("?" for a value without one, which a test rules out).
template <NamedEnum E>
std::string name_of(E value) {
  for (const auto& n : enum_names(E{}))
    if (n.value == value) return n.name;
  return "?";
}

/// Every name of E, in declaration order.
template <NamedEnum E>
std::vector<std::string> names_of() {
  std::vector<std::string> out;
  for (const auto& n : enum_names(E{})) out.emplace_back(n.name);
  return out;
}

/// "a, b, c": the names of E for messages and --help.
template <NamedEnum E>
std::string name_list() {
  std::string out;
  for (const auto& n : enum_names(E{})) out += (out.empty() ? "" : ", ") + std::string(n.name);
  return out;
}

/// The value named `text`; throws InputError(where, "unknown value 'x' (expected one of:
/// a, b)") otherwise.
template <NamedEnum E>
E parse_enum(std::string_view text, const std::string& where) {
  for (const auto& n : enum_names(E{}))
    if (text == n.name) return n.value;
  throw InputError(
      where, "unknown value '" + std::string(text) + "' (expected one of: " + name_list<E>() + ")");
}

namespace params {

// ---- Typed values ---------------------------------------------------------------------

/// The kinds of value a field holds.
enum class Type { kBool, kInt, kDouble, kString, kEnum };

/// The name of a type in --list-keys ("int", "double", ...).
const char* type_name(Type t);

/// Text ("key=value" on the command line) to the JSON value of a field of type `t`:
/// booleans true/false/1/0, integers (also 1e7), finite numbers, strings and enumeration
/// names as text. Throws InputError naming `where` for text that is not of the type.
Json parse_text(Type t, const std::string& text, const std::string& where);

/// Reads a JSON value as T: bool, an integral type (range-checked), double (finite),
/// std::string or a NamedEnum (by name). Throws InputError naming `where`.
template <typename T>
T value_from_json(const Json& v, const std::string& where) {
  if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) throw InputError(where, "expected true or false");
    return v.get<bool>();
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!v.is_string()) throw InputError(where, "expected a string");
    return v.get<std::string>();
  } else if constexpr (NamedEnum<T>) {
    if (!v.is_string()) throw InputError(where, "expected one of: " + name_list<T>());
    return parse_enum<T>(v.get<std::string>(), where);
  } else if constexpr (std::is_integral_v<T>) {
    if (!v.is_number_integer()) throw InputError(where, "expected an integer");
    if constexpr (std::is_unsigned_v<T>) {
      if (v.is_number_unsigned()) return static_cast<T>(v.get<std::uint64_t>());
      if (v.get<std::int64_t>() < 0) throw InputError(where, "must be >= 0");
      return static_cast<T>(v.get<std::int64_t>());
    } else {
      if (v.is_number_unsigned() &&
          v.get<std::uint64_t>() > std::uint64_t{std::numeric_limits<std::int64_t>::max()})
        throw InputError(where, "is out of range for an integer of this key");
      const std::int64_t i = v.get<std::int64_t>();
      if (i < std::int64_t{std::numeric_limits<T>::min()} ||
          i > std::int64_t{std::numeric_limits<T>::max()})
        throw InputError(where, "is out of range for an integer of this key");
      return static_cast<T>(i);
    }
  } else {
    static_assert(std::is_floating_point_v<T>, "unsupported parameter type");
    if (!v.is_number()) throw InputError(where, "expected a number");
    const double d = v.get<double>();
    if (!(d - d == 0.0)) throw InputError(where, "must be a finite number");
    return static_cast<T>(d);
  }
}

/// The JSON value of T (an enumeration by its name).
template <typename T>
Json value_to_json(const T& value) {
  if constexpr (NamedEnum<T>)
    return Json(name_of(value));
  else
    return Json(value);
}

/// The Type of a C++ field type.
template <typename T>
constexpr Type type_of() {
  if constexpr (std::is_same_v<T, bool>)
    return Type::kBool;
  else if constexpr (std::is_same_v<T, std::string>)
    return Type::kString;
  else if constexpr (NamedEnum<T>)
    return Type::kEnum;
  else if constexpr (std::is_integral_v<T>)
    return Type::kInt;
  else
    return Type::kDouble;
}

/// The interval a number field must lie in; the default admits every finite number.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  /// [lo, hi]
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  /// (lo, hi]
  static Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }
  /// (lo, hi)
  static Range open(double lo, double hi) { return {lo, hi, true, true}; }
  /// [lo, hi)
  static Range closed_open(double lo, double hi) { return {lo, hi, false, true}; }
  /// >= lo
  static Range at_least(double lo) { return closed(lo, std::numeric_limits<double>::infinity()); }
  /// > lo
  static Range above(double lo) { return open_closed(lo, std::numeric_limits<double>::infinity()); }

  /// Whether x is finite and lies in the range (NaN and infinities never do).
  bool contains(double x) const {
    return std::isfinite(x) && (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  /// Whether this is the default range (no bound of its own).
  bool unbounded() const { return std::isinf(lo) && std::isinf(hi) && lo < 0 && hi > 0; }
  /// "in (0, 1]", ">= 1" or "> 0" for messages and --help.
  std::string text() const;
};

/// A JSON value as text for messages and --help: numbers in their shortest form (100 for
/// 100.0, nan where JSON would write null), anything else as JSON.
std::string number_text(const Json& v);

/// The command-line flag of a key: "--" and the key with '_' written '-' (gamma_I:
/// --gamma-I).
std::string flag_name(const std::string& key);

/// Tags say which owners a field applies to (e.g. which algorithms); a lookup passes the
/// owner's tags and sees the fields that share one. kAllTags: every owner.
inline constexpr unsigned kAllTags = ~0u;

// ---- Fields and tables ------------------------------------------------------------

/// One field of struct S: its key, meaning, type, names (enumerations), tags, and how to
/// read and write it as JSON.
template <typename S>
struct Field {
  std::string name;
  std::string doc;
  Type type = Type::kDouble;
  std::vector<std::string> choices;  ///< names of an enumeration's values
  unsigned tags = kAllTags;
  Range range;  ///< where a number must lie (Table::in)
  std::function<Json(const S&)> get;
  /// Sets the field from a JSON value of its type without the range check (assign).
  std::function<void(S&, const Json&, const std::string&)> set;

  /// Throws InputError naming `where` ("where: must be in (0, 1], got 2") when `v` is a
  /// number outside the field's range.
  void require_in_range(const Json& v, const std::string& where) const {
    if (v.is_number() && !range.contains(v.get<double>()))
      throw InputError(where, "must be " + range.text() + ", got " + number_text(v));
  }

  /// Sets the field from a JSON value of its type within its range; throws InputError
  /// naming `where` and leaves `s` as it was.
  void assign(S& s, const Json& v, const std::string& where) const {
    require_in_range(v, where);
    set(s, v, where);
  }
};

/// The fields of struct S, each named once. Defaults are those of a default-constructed
/// S (or of the S passed to describe()), never restated in the docs.
template <typename S>
class Table {
 public:
  /// A field reached by `access(s)`, a function returning a reference to it, e.g.
  /// add("gamma", +[](Config& c) -> double& { return c.gae.gamma; }, "discount").
  template <typename F>
  requires std::is_lvalue_reference_v<std::invoke_result_t<F, S&>> Table& add(
      std::string name, F access, std::string doc, unsigned tags = kAllTags) {
    using T = std::remove_cvref_t<std::invoke_result_t<F, S&>>;
    Field<S> f;
    f.name = std::move(name);
    f.doc = std::move(doc);
    f.type = type_of<T>();
    if constexpr (NamedEnum<T>) f.choices = names_of<T>();
    f.tags = tags;
    f.get = [access](const S& s) { return value_to_json<T>(access(const_cast<S&>(s))); };
    f.set = [access](S& s, const Json& v, const std::string& where) {
      access(s) = value_from_json<T>(v, where);
    };
    fields_.push_back(std::move(f));
    return *this;
  }

  /// A field that is a data member of S (or of a base of S): add("clip", &PidLagParams::clip, "PPO
  /// clip").
  template <typename T, typename B>
  requires std::is_base_of_v<B, S> Table& add(std::string name, T B::*member, std::string doc,
                                              unsigned tags = kAllTags) {
    return add(
        std::move(name), [member](S& s) -> T& { return s.*member; }, std::move(doc), tags);
  }

  /// Every field of `sub`, a table of the struct M inside S at `access(s)`, under the
  /// names prefix + name (e.g. "mice." + "h"), with the given tags.
  template <typename M, typename F>
  Table& embed(const std::string& prefix, const Table<M>& sub, F access, unsigned tags = kAllTags) {
    for (const Field<M>& g : sub.fields()) embed_field(prefix + g.name, g, access, tags);
    return *this;
  }

  /// The fields of `sub` named in `names`, each as {its key in sub, its key here}, in that
  /// order (e.g. {{"target_kl", "pid_kl"}}: a choice of a sub-struct's keys under this
  /// owner's names, with the sub-struct's docs and ranges).
  template <typename M, typename F>
  Table& embed(const Table<M>& sub, F access,
               std::initializer_list<std::pair<std::string, std::string>> names,
               unsigned tags = kAllTags) {
    for (const auto& [from, to] : names)
      embed_field(to, sub.at(from, "embed", "a table"), access, tags);
    return *this;
  }

  /// The range of the field added last (a number's), checked wherever it is set and by
  /// check().
  Table& in(Range r) {
    fields_.back().range = r;
    return *this;
  }

  /// The range of the field called `name` (e.g. an embedded one this owner narrows);
  /// throws InputError for a name the table lacks.
  Table& in(const std::string& name, Range r) {
    for (Field<S>& f : fields_)
      if (f.name == name) {
        f.range = r;
        return *this;
      }
    throw InputError("params::Table::in", "no key '" + name + "'");
  }

  /// Checks every number field with these tags against its range (every double for being
  /// finite); throws InputError naming name_of_key(key) (e.g. flag_name) for the first
  /// one outside.
  template <typename Namer>
  void check(const S& s, Namer name_of_key, unsigned tags = kAllTags) const {
    for (const Field<S>& f : fields_)
      if ((f.tags & tags) != 0) f.require_in_range(f.get(s), name_of_key(f.name));
  }

  /// check() naming each key as it is.
  void check(const S& s) const {
    check(s, [](const std::string& key) { return key; });
  }

  /// All fields in the order they were added.
  const std::vector<Field<S>>& fields() const { return fields_; }

  /// The field called `name` among those sharing a tag with `tags`, or nullptr.
  const Field<S>* find(const std::string& name, unsigned tags = kAllTags) const {
    for (const Field<S>& f : fields_)
      if ((f.tags & tags) != 0 && f.name == name) return &f;
    return nullptr;
  }

  /// The field called `name`; throws InputError(where, "unknown key 'x' for <owner>
  /// (known: ...)") listing the keys with these tags.
  const Field<S>& at(const std::string& name, const std::string& where, const std::string& owner,
                     unsigned tags = kAllTags) const {
    if (const Field<S>* f = find(name, tags)) return *f;
    std::string known;
    for (const Field<S>& f : fields_)
      if ((f.tags & tags) != 0) known += (known.empty() ? "" : ", ") + f.name;
    throw InputError(where, "unknown key '" + name + "' for " + owner + " (known: " + known + ")");
  }

  /// Sets `name` from text; messages name "where: key name".
  void set_text(S& s, const std::string& name, const std::string& text, const std::string& where,
                const std::string& owner, unsigned tags = kAllTags) const {
    const Field<S>& f = at(name, where, owner, tags);
    const std::string what = where + ": key " + name;
    f.assign(s, parse_text(f.type, text, what), what);
  }

  /// Applies "key=value"; `where` names the argument.
  void apply_assignment(S& s, const std::string& assignment, const std::string& owner,
                        unsigned tags = kAllTags) const {
    const auto eq = assignment.find('=');
    const std::string where = "argument '" + assignment + "'";
    if (eq == std::string::npos || eq == 0) throw InputError(where, "expected key=value");
    set_text(s, assignment.substr(0, eq), assignment.substr(eq + 1), where, owner, tags);
  }

  /// Sets every key of a JSON object; `where` names the file.
  void apply_json(S& s, const Json& obj, const std::string& where, const std::string& owner,
                  unsigned tags = kAllTags) const {
    if (!obj.is_object()) throw InputError(where, "expected a JSON object of key: value");
    for (const auto& [name, value] : obj.items())
      at(name, where, owner, tags).assign(s, value, where + ": key " + name);
  }

  /// Every field with these tags and its value, as a JSON object.
  Json to_json(const S& s, unsigned tags = kAllTags) const {
    Json j = Json::object();
    for (const Field<S>& f : fields_)
      if ((f.tags & tags) != 0) j[f.name] = f.get(s);
    return j;
  }

  /// One line per field with these tags: name, value in `defaults`, type and meaning
  /// (with the names of an enumeration's values).
  std::string describe(const S& defaults, unsigned tags = kAllTags) const;

 private:
  // `g` of the struct M at access(s) as a field of S called `name`.
  template <typename M, typename F>
  void embed_field(std::string name, const Field<M>& g, F access, unsigned tags) {
    Field<S> f;
    f.name = std::move(name);
    f.doc = g.doc;
    f.type = g.type;
    f.choices = g.choices;
    f.tags = tags & g.tags;
    f.range = g.range;
    f.get = [access, get = g.get](const S& s) { return get(access(const_cast<S&>(s))); };
    f.set = [access, set = g.set](S& s, const Json& v, const std::string& where) {
      set(access(s), v, where);
    };
    fields_.push_back(std::move(f));
  }

  std::vector<Field<S>> fields_;
};

/// One --list-keys line: "  name  default  type  doc [range] [choices]".
std::string describe_line(const std::string& name, const Json& value, Type type,
                          const std::string& doc, const Range& range,
                          const std::vector<std::string>& choices);

template <typename S>
std::string Table<S>::describe(const S& defaults, unsigned tags) const {
  std::string out;
  for (const Field<S>& f : fields_)
    if ((f.tags & tags) != 0)
      out += describe_line(f.name, f.get(defaults), f.type, f.doc, f.range, f.choices);
  return out;
}

}  // namespace params
}  // namespace mice
