// Tests of lib/params.hpp: enumeration names, the field table's JSON and text round trips,
// its messages, tags, embedded tables and the live defaults of describe().
// Source: lib/params.cpp.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <string>

#include "lib/error.hpp"
#include "lib/params.hpp"

namespace {

using namespace mice;

enum class Colour { kRed, kGreen, kBlue };
constexpr std::array<EnumName<Colour>, 3> enum_names(Colour) {
  return {{{Colour::kRed, "red"}, {Colour::kGreen, "green"}, {Colour::kBlue, "blue"}}};
}

struct Inner {
  double rate = 0.5;
  Colour colour = Colour::kGreen;
};

struct Outer {
  std::int64_t steps = 1000;
  int small = 3;
  std::uint64_t seed = 7;
  bool flag = true;
  std::string name = "x";
  Inner inner;
  Inner other;
};

params::Table<Inner> inner_table() {
  params::Table<Inner> t;
  t.add("rate", &Inner::rate, "a rate").add("colour", &Inner::colour, "a colour");
  return t;
}

// Tag 1: only owner "a"; tag 2: only owner "b".
params::Table<Outer> outer_table() {
  params::Table<Outer> t;
  t.add("steps", &Outer::steps, "steps")
      .add("small", &Outer::small, "a 32-bit integer", 1u)
      .add("seed", &Outer::seed, "seed")
      .add("flag", &Outer::flag, "flag", 2u)
      .add("name", &Outer::name, "name")
      .add(
          "rate", +[](Outer& o) -> double& { return o.other.rate; }, "the other rate", 2u)
      .embed(
          "inner.", inner_table(), +[](Outer& o) -> Inner& { return o.inner; });
  return t;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("enumeration names round-trip and unknown names list the choices", "[params]") {
  for (const Colour c : {Colour::kRed, Colour::kGreen, Colour::kBlue})
    CHECK(parse_enum<Colour>(name_of(c), "c") == c);
  CHECK(name_of(Colour::kBlue) == "blue");
  CHECK(names_of<Colour>() == std::vector<std::string>{"red", "green", "blue"});
  CHECK(message_of([] { parse_enum<Colour>("pink", "--colour"); }) ==
        "--colour: unknown value 'pink' (expected one of: red, green, blue)");
}

TEST_CASE("a table's JSON round-trips every field, nested and embedded ones included", "[params]") {
  const auto t = outer_table();
  Outer a;
  a.steps = 5;
  a.small = -2;
  a.seed = ~std::uint64_t{0};
  a.flag = false;
  a.name = "run";
  a.inner = {0.25, Colour::kBlue};
  a.other.rate = 0.125;
  const Json j = t.to_json(a);
  CHECK(j.at("inner.colour") == "blue");
  CHECK(j.at("seed").get<std::uint64_t>() == ~std::uint64_t{0});
  Outer b;
  t.apply_json(b, j, "file.json", "owner");
  CHECK(t.to_json(b) == j);
  CHECK(b.seed == a.seed);
  CHECK(b.inner.colour == Colour::kBlue);
  CHECK(b.other.rate == 0.125);
  CHECK(b.inner.rate == 0.25);
}

TEST_CASE("text values are parsed as the field's type with messages naming the key", "[params]") {
  const auto t = outer_table();
  Outer o;
  t.set_text(o, "steps", "1e7", "arg", "owner");
  CHECK(o.steps == 10'000'000);
  t.apply_assignment(o, "inner.colour=red", "owner");
  CHECK(o.inner.colour == Colour::kRed);
  t.apply_assignment(o, "flag=0", "owner");
  CHECK(!o.flag);
  t.apply_assignment(o, "seed=18446744073709551615", "owner");
  CHECK(o.seed == ~std::uint64_t{0});
  CHECK(message_of([&] { t.apply_assignment(o, "steps=2.5", "owner"); }) ==
        "argument 'steps=2.5': key steps: expected an integer, got '2.5'");
  CHECK(message_of([&] { t.apply_assignment(o, "inner.rate=nan", "owner"); }) ==
        "argument 'inner.rate=nan': key inner.rate: must be a finite number, got 'nan'");
  CHECK(message_of([&] { t.apply_assignment(o, "flag=yes", "owner"); }) ==
        "argument 'flag=yes': key flag: expected true or false, got 'yes'");
  CHECK(message_of([&] { t.apply_assignment(o, "inner.colour=pink", "owner"); }) ==
        "argument 'inner.colour=pink': key inner.colour: unknown value 'pink' (expected one "
        "of: red, green, blue)");
  CHECK(message_of([&] {
          t.apply_assignment(o, "small=3000000000", "owner", 1u);
        }).find("key small: is out of range") != std::string::npos);
  // Beyond int64 for a signed field: refused, not clamped.
  CHECK(message_of([&] { t.apply_assignment(o, "steps=9223372036854775808", "owner"); }) ==
        "argument 'steps=9223372036854775808': key steps: is out of range for an integer of this "
        "key");
  CHECK(message_of([&] {
          t.apply_assignment(o, "seed=18446744073709551616", "owner");
        }).find("expected an integer") != std::string::npos);
  CHECK(message_of([&] { t.apply_assignment(o, "seed=-1", "owner"); }) ==
        "argument 'seed=-1': key seed: must be >= 0");
  CHECK(message_of([&] { t.apply_assignment(o, "steps", "owner"); }) ==
        "argument 'steps': expected key=value");
  // JSON values must have the field's type.
  CHECK(message_of([&] {
          t.apply_json(o, Json{{"steps", 1.5}}, "f.json", "owner");
        }) == "f.json: key steps: expected an integer");
  CHECK(message_of([&] {
          t.apply_json(o, Json{{"name", 3}}, "f.json", "owner");
        }) == "f.json: key name: expected a string");
  CHECK(message_of([&] { t.apply_json(o, Json::array(), "f.json", "owner"); }) ==
        "f.json: expected a JSON object of key: value");
}

TEST_CASE("tags hide the fields of other owners and unknown keys list the known ones", "[params]") {
  const auto t = outer_table();
  Outer o;
  CHECK(t.find("small", 1u) != nullptr);
  CHECK(t.find("small", 2u) == nullptr);
  CHECK(t.find("flag", 2u) != nullptr);
  CHECK(t.to_json(o, 1u).contains("small"));
  CHECK(!t.to_json(o, 1u).contains("flag"));
  CHECK(message_of([&] { t.apply_assignment(o, "small=1", "b", 2u); }) ==
        "argument 'small=1': unknown key 'small' for b (known: steps, seed, flag, name, rate, "
        "inner.rate, inner.colour)");
}

TEST_CASE("describe prints the live default of each field and an enumeration's choices",
          "[params]") {
  const auto t = outer_table();
  Outer defaults;
  const std::string d = t.describe(defaults);
  CHECK(d.find("steps") != std::string::npos);
  CHECK(d.find("1000") != std::string::npos);
  CHECK(d.find("\"green\"") != std::string::npos);
  CHECK(d.find("(one of: red, green, blue)") != std::string::npos);
  defaults.steps = 424242;
  CHECK(t.describe(defaults).find("424242") != std::string::npos);
  // One line per field.
  CHECK(std::count(d.begin(), d.end(), '\n') == std::ptrdiff_t(t.fields().size()));
}
