#include "lib/comm.hpp"

#include <cstdlib>

namespace mice {

void SerialComm::abort(int status) { std::exit(status); }

Comm& serial_comm() {
  static SerialComm comm;
  return comm;
}

}  // namespace mice
