// Helpers of the picture tests: scratch folders, PNG signature checks, and skipping a
// test case when gnuplot is missing.
#pragma once

#include <unistd.h>
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "lib/plot/plot.hpp"

namespace mice::testing {

/// A fresh empty folder for one test case (`prefix` names the suite).
inline std::filesystem::path scratch_dir(const std::string& prefix, const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    (prefix + "-" + std::to_string(::getpid()) + "-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// True when `path` starts with the 8-byte PNG signature and is larger than `min_bytes`.
inline bool is_png(const std::filesystem::path& path, std::uintmax_t min_bytes) {
  std::ifstream in(path, std::ios::binary);
  unsigned char head[8] = {};
  in.read(reinterpret_cast<char*>(head), 8);
  const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return in.gcount() == 8 && std::equal(head, head + 8, signature) &&
         std::filesystem::file_size(path) > min_bytes;
}

/// Number of entries in a folder (a failed run must not leave a temporary file behind).
inline std::size_t entries(const std::filesystem::path& dir) {
  return static_cast<std::size_t>(std::distance(std::filesystem::directory_iterator(dir),
                                                std::filesystem::directory_iterator{}));
}

}  // namespace mice::testing

/// Skips the calling test case when gnuplot is missing.
#define REQUIRE_GNUPLOT()                           \
  if (!::mice::plot::gnuplot_available()) {         \
    WARN("gnuplot is not installed: test skipped"); \
    SUCCEED();                                      \
    return;                                         \
  }
