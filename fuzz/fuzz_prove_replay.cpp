// Fuzz target: `mice prove --replay` descriptors (proofs_check/suite.hpp replay, the
// format save_case writes; docs/theory.md). Every input either replays or is refused with
// InputError, or stops with NumericalError (a solve that cannot be done); any other
// exception, a crash or a sanitizer report is a bug. The model and policy files a
// descriptor names are those of the project's proof corpus, copied once into a private
// folder beside the input, so mutations reach the descriptor's own fields (check,
// variant, tolerance, c^I, delta, recorded sides) and its references.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz/fuzz_target.hpp"
#include "lib/error.hpp"
#include "proofs_check/suite.hpp"

#ifndef MICE_PROOFS_CORPUS_DIR
#error "MICE_PROOFS_CORPUS_DIR must name proofs_check/corpus"
#endif

namespace {

namespace fs = std::filesystem;

// The private folder: the corpus's referenced files (not its descriptors), made once and
// removed at exit.
struct Folder {
  fs::path dir;
  Folder() : dir(fs::temp_directory_path() / ("mice-fuzz-replay-" + std::to_string(::getpid()))) {
    fs::create_directories(dir);
    for (const auto& e : fs::directory_iterator(MICE_PROOFS_CORPUS_DIR)) {
      const std::string name = e.path().filename().string();
      const bool referenced = name.find(".model.json") != std::string::npos ||
                              name.find(".pi.json") != std::string::npos ||
                              name.find(".pi_next.json") != std::string::npos ||
                              name.find(".problem9.json") != std::string::npos;
      if (referenced) fs::copy_file(e.path(), dir / name, fs::copy_options::overwrite_existing);
    }
  }
  ~Folder() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

const fs::path& folder() {
  static const Folder f;
  return f.dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mice;
  const fs::path input = folder() / "input.json";
  {
    std::ofstream out(input, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const proofs::Replay r = proofs::replay(input.string());
    fuzz::require(r.check != nullptr, "a replay names its check");
    ++fuzz::accepted;
  } catch (const InputError&) {
  } catch (const NumericalError&) {
  }
  return 0;
}
