// What the fuzz targets share: the libFuzzer entry point, the count of inputs a target
// accepted, and the check that stops a run on a broken property.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

/// libFuzzer's entry point; each target defines it. Returns 0 for every input; an input
/// that breaks a property aborts (a crash libFuzzer reports and keeps).
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace mice::fuzz {

/// Inputs the target accepted as a whole (parsed and validated); read by the replay
/// driver's --min-accepted.
inline std::size_t accepted = 0;

/// Aborts with `what` when `ok` is false: a property the parser promises is broken.
inline void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz property broken: %s\n", what);
  std::abort();
}

/// The input bytes as a string.
inline std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace mice::fuzz
