// Runs a fuzz target on files without libFuzzer, so the ordinary build (any compiler)
// replays the seed corpus and every input a fuzzing run once crashed on (ctest's
// fuzz:* tests).
//   fuzz_replay_TARGET [--min-accepted N] FILE_OR_FOLDER...
// Exits 1 when fewer than N inputs were accepted as a whole (the seeds are meant to be
// valid, so that mutations start deep inside the parser), 2 on a bad argument; a broken
// property aborts.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "fuzz/fuzz_target.hpp"

namespace fs = std::filesystem;

namespace {

// Feeds one file to the target.
void replay(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<char> bytes{std::istreambuf_iterator<char>(in),
                                std::istreambuf_iterator<char>()};
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t min_accepted = 0, inputs = 0;
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--min-accepted" && i + 1 < argc) {
      min_accepted = std::stoul(argv[++i]);
    } else if (fs::is_directory(arg)) {
      for (const auto& e : fs::directory_iterator(arg))
        if (e.is_regular_file()) files.push_back(e.path());
    } else if (fs::is_regular_file(arg)) {
      files.push_back(arg);
    } else {
      std::fprintf(stderr, "%s: not a file or folder\n", arg.c_str());
      return 2;
    }
  }
  // In name order, so a failure reproduces the same way.
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    replay(f);
    ++inputs;
  }
  std::printf("replayed %zu inputs, %zu accepted as a whole\n", inputs, mice::fuzz::accepted);
  if (mice::fuzz::accepted < min_accepted) {
    std::fprintf(stderr, "expected at least %zu accepted inputs\n", min_accepted);
    return 1;
  }
  return 0;
}
