// lib/comm: the one-process group and Comm::gather_concat on it (several processes:
// tests/deep/train/mpi_cli.sh, through the episode window and MICE's memory).
// Source: lib/comm.cpp.
#include <catch2/catch.hpp>
#include <vector>

#include "lib/comm.hpp"

using namespace mice;

TEST_CASE("gather_concat on one process returns its own values at offset 0", "[comm]") {
  Comm& comm = serial_comm();
  std::vector<double> all = {9.0, 9.0, 9.0, 9.0, 9.0};  // replaced, not appended to
  CHECK(comm.gather_concat({1.5, -2.0, 3.25}, all) == 0);
  CHECK(all == std::vector<double>{1.5, -2.0, 3.25});
  CHECK(comm.gather_concat({}, all) == 0);
  CHECK(all.empty());
}
