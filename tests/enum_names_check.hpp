// A check shared by the module tests: the names of an enumeration (lib/params.hpp) are
// distinct, parse back to their values, and an unknown name is refused.
#pragma once

#include <catch2/catch.hpp>

#include <set>
#include <string>

#include "lib/error.hpp"
#include "lib/params.hpp"

namespace mice::test {

template <NamedEnum E>
void check_enum_names() {
  std::set<std::string> seen;
  for (const auto& n : enum_names(E{})) {
    INFO(n.name);
    CHECK(seen.insert(n.name).second);
    CHECK(parse_enum<E>(n.name, "test") == n.value);
    CHECK(name_of(n.value) == n.name);
  }
  CHECK_THROWS_AS(parse_enum<E>("no-such-name", "test"), InputError);
}

}  // namespace mice::test
