// Tests of lib/params.hpp: enumeration names, the field table's JSON and text round trips,
// its messages, tags, ranges, embedded tables and the live defaults of describe().
// Source: lib/params.cpp.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>

#include "lib/error.hpp"
#include "lib/params.hpp"
#include "tests/input_error_message.hpp"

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

struct Ranged {
  double rate = 0.5;
  std::int64_t count = 10;
  double free = 1.0;
};

params::Table<Ranged> ranged_table() {
  using params::Range;
  params::Table<Ranged> t;
  t.add("rate", &Ranged::rate, "a rate")
      .in(Range::open_closed(0, 1))
      .add("count", &Ranged::count, "a count")
      .in(Range::closed(1, 100))
      .add("free_value", &Ranged::free, "any finite number");
  return t;
}

struct Holder {
  Ranged ranged;
};

using test::input_error_message;

}  // namespace

TEST_CASE("enumeration names round-trip and unknown names list the choices", "[params]") {
  for (const Colour c : {Colour::kRed, Colour::kGreen, Colour::kBlue})
    CHECK(parse_enum<Colour>(name_of(c), "c") == c);
  CHECK(name_of(Colour::kBlue) == "blue");
  CHECK(names_of<Colour>() == std::vector<std::string>{"red", "green", "blue"});
  CHECK(input_error_message([] { parse_enum<Colour>("pink", "--colour"); }) ==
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
  t.apply_assignment(o, "flag=false", "owner");
  CHECK(!o.flag);
  // Booleans are the words only; numbers are decimal (no hex floats, no leading space).
  CHECK(input_error_message([&] { t.apply_assignment(o, "flag=1", "owner"); }) ==
        "argument 'flag=1': key flag: expected true or false, got '1'");
  CHECK(input_error_message([&] { t.apply_assignment(o, "inner.rate=0x1p-3", "owner"); }) ==
        "argument 'inner.rate=0x1p-3': key inner.rate: expected a number, got '0x1p-3'");
  CHECK(input_error_message([&] { t.apply_assignment(o, "inner.rate= 0.5", "owner"); }) ==
        "argument 'inner.rate= 0.5': key inner.rate: expected a number, got ' 0.5'");
  t.apply_assignment(o, "seed=18446744073709551615", "owner");
  CHECK(o.seed == ~std::uint64_t{0});
  CHECK(input_error_message([&] { t.apply_assignment(o, "steps=2.5", "owner"); }) ==
        "argument 'steps=2.5': key steps: expected an integer, got '2.5'");
  CHECK(input_error_message([&] { t.apply_assignment(o, "inner.rate=nan", "owner"); }) ==
        "argument 'inner.rate=nan': key inner.rate: must be a finite number, got 'nan'");
  CHECK(input_error_message([&] { t.apply_assignment(o, "flag=yes", "owner"); }) ==
        "argument 'flag=yes': key flag: expected true or false, got 'yes'");
  CHECK(input_error_message([&] { t.apply_assignment(o, "inner.colour=pink", "owner"); }) ==
        "argument 'inner.colour=pink': key inner.colour: unknown value 'pink' (expected one "
        "of: red, green, blue)");
  CHECK(input_error_message([&] {
          t.apply_assignment(o, "small=3000000000", "owner", 1u);
        }).find("key small: is out of range") != std::string::npos);
  // Beyond int64 for a signed field: refused, not clamped.
  CHECK(input_error_message([&] { t.apply_assignment(o, "steps=9223372036854775808", "owner"); }) ==
        "argument 'steps=9223372036854775808': key steps: is out of range for an integer of this "
        "key");
  CHECK(input_error_message([&] { t.apply_assignment(o, "seed=18446744073709551616", "owner"); }) ==
        "argument 'seed=18446744073709551616': key seed: 18446744073709551616 is out of range "
        "[0, 18446744073709551615]");
  CHECK(input_error_message([&] { t.apply_assignment(o, "seed=-1", "owner"); }) ==
        "argument 'seed=-1': key seed: must be >= 0");
  CHECK(input_error_message([&] { t.apply_assignment(o, "steps", "owner"); }) ==
        "argument 'steps': expected key=value");
  // JSON values must have the field's type.
  CHECK(input_error_message([&] {
          t.apply_json(o, Json{{"steps", 1.5}}, "f.json", "owner");
        }) == "f.json: key steps: expected an integer");
  CHECK(input_error_message([&] {
          t.apply_json(o, Json{{"name", 3}}, "f.json", "owner");
        }) == "f.json: key name: expected a string");
  CHECK(input_error_message([&] { t.apply_json(o, Json::array(), "f.json", "owner"); }) ==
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
  CHECK(input_error_message([&] { t.apply_assignment(o, "small=1", "b", 2u); }) ==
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

TEST_CASE("ranges are checked wherever a field is set and by check()", "[params]") {
  using params::Range;
  // The text of each kind of range, and what it contains.
  CHECK(Range::open_closed(0, 1).text() == "in (0, 1]");
  CHECK(Range::closed_open(0, 0.5).text() == "in [0, 0.5)");
  CHECK(Range::closed(1, 1e12).text() == "in [1, 1000000000000]");
  CHECK(Range::at_least(1).text() == ">= 1");
  CHECK(Range::above(0).text() == "> 0");
  CHECK(Range{}.text() == "a finite number");
  CHECK(!Range::open_closed(0, 1).contains(0.0));
  CHECK(Range::open_closed(0, 1).contains(1.0));
  CHECK(!Range::open_closed(0, 1).contains(NAN));
  CHECK(!Range{}.contains(INFINITY));
  CHECK(Range{}.contains(-1e300));

  // Text and JSON outside the range are refused with the key and the value, and the
  // struct keeps its value.
  const auto t = ranged_table();
  Ranged r;
  CHECK(input_error_message([&] { t.set_text(r, "rate", "0", "arg", "owner"); }) ==
        "arg: key rate: must be in (0, 1], got 0");
  CHECK(input_error_message([&] {
          t.apply_json(r, Json{{"count", 101}}, "f.json", "owner");
        }) == "f.json: key count: must be in [1, 100], got 101");
  CHECK(r.rate == 0.5);
  CHECK(r.count == 10);
  t.set_text(r, "rate", "1", "arg", "owner");
  CHECK(r.rate == 1.0);

  // check() sees values set in code, names the key as asked, and refuses non-finite
  // doubles of unbounded fields.
  Ranged ok;
  CHECK_NOTHROW(t.check(ok, params::flag_name));
  Ranged bad;
  bad.rate = 2.0;
  CHECK(input_error_message([&] { t.check(bad, params::flag_name); }) ==
        "--rate: must be in (0, 1], got 2");
  bad = Ranged{};
  bad.free = INFINITY;
  CHECK(input_error_message([&] { t.check(bad, params::flag_name); }) ==
        "--free-value: must be a finite number, got inf");

  // An owner narrows an embedded field's range by name; an unknown name is refused.
  auto narrowed = ranged_table();
  narrowed.in("rate", Range::open(0, 0.5));
  CHECK(input_error_message([&] { narrowed.set_text(r, "rate", "0.75", "arg", "owner"); }) ==
        "arg: key rate: must be in (0, 0.5), got 0.75");
  CHECK_THROWS_AS(narrowed.in("missing", Range::at_least(0)), InputError);

  // describe() shows a bounded field's range.
  CHECK(t.describe(Ranged{}).find("a rate (in (0, 1])") != std::string::npos);
}

TEST_CASE("flag names, and a chosen renamed subset of an embedded table keeps its ranges",
          "[params]") {
  CHECK(params::flag_name("gamma_I") == "--gamma-I");
  CHECK(params::flag_name("episode_length") == "--episode-length");
  params::Table<Holder> t;
  t.embed(ranged_table(), [](Holder& h) -> Ranged& { return h.ranged; }, {{"rate", "r"}});
  REQUIRE(t.fields().size() == 1);
  CHECK(t.fields()[0].name == "r");
  Holder h;
  t.set_text(h, "r", "0.25", "arg", "owner");
  CHECK(h.ranged.rate == 0.25);
  CHECK(input_error_message([&] { t.set_text(h, "r", "2", "arg", "owner"); }) ==
        "arg: key r: must be in (0, 1], got 2");
  CHECK(input_error_message([&] {
          t.set_text(h, "rate", "0.5", "arg", "owner");
        }).find("unknown key") != std::string::npos);
  CHECK_THROWS_AS(
      t.embed(ranged_table(), [](Holder& x) -> Ranged& { return x.ranged; }, {{"missing", "m"}}),
      InputError);
}
