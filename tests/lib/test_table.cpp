// Text tables align text left and numbers right.
// Source: lib/table.cpp.
#include <catch2/catch.hpp>

#include <sstream>

#include "lib/table.hpp"

using namespace mice;

TEST_CASE("columns are aligned", "[table]") {
  TextTable t({"name", "value"});
  t.add_row({"a", "1.5"});
  t.add_row({"longer", "22"});
  std::ostringstream out;
  t.print(out);
  CHECK(out.str() == "name    value\n-------------\na         1.5\nlonger     22\n");
  CHECK_THROWS(t.add_row({"only one"}));
  CHECK(fmt_g(1.0 / 3.0, 3) == "0.333");
}
