#include "lib/comm.hpp"

#include <algorithm>
#include <cstdlib>

namespace mice {

std::size_t Comm::gather_concat(const std::vector<double>& mine, std::vector<double>& all) {
  // Counts per process, summed.
  const int ranks = size(), me = rank();
  all.assign(static_cast<std::size_t>(ranks), 0.0);
  all[static_cast<std::size_t>(me)] = static_cast<double>(mine.size());
  allreduce_sum(all.data(), ranks);
  std::size_t offset = 0, total = 0;
  for (int r = 0; r < ranks; ++r) {
    const auto n = static_cast<std::size_t>(all[static_cast<std::size_t>(r)]);
    if (r < me) offset += n;
    total += n;
  }
  // Each process's values at its offset, zeros elsewhere, summed.
  all.assign(total, 0.0);
  std::copy(mine.begin(), mine.end(), all.begin() + static_cast<std::ptrdiff_t>(offset));
  allreduce_sum(all.data(), static_cast<Index>(total));
  return offset;
}

void SerialComm::abort(int status) { std::exit(status); }

Comm& serial_comm() {
  static SerialComm comm;
  return comm;
}

}  // namespace mice
