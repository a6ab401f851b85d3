// Tests of lib/file_writer: jobs run in submission order, a failure reaches the
// submitting thread and drops what was queued after it, and destruction drains.
// Source: lib/file_writer.cpp.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <vector>

#include "lib/error.hpp"
#include "lib/file_writer.hpp"

using mice::FileWriter;
namespace fs = std::filesystem;

namespace {
std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST_CASE("file writer: jobs run in the order queued, and finish waits for them", "[file_writer]") {
  const fs::path dir = fs::temp_directory_path() / "mice_test_file_writer";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<int> order;
  {
    FileWriter files(2);
    for (int i = 0; i < 20; ++i) files.queue([&order, i] { order.push_back(i); });
    files.write((dir / "a.txt").string(), "first");
    files.write((dir / "a.txt").string(), "second");
    files.finish();
    CHECK(read(dir / "a.txt") == "second");
    CHECK(order.size() == 20);
    for (int i = 0; i < 20; ++i) CHECK(order[static_cast<std::size_t>(i)] == i);
    // Destruction runs what is still queued.
    files.write((dir / "b.txt").string(), "last");
  }
  CHECK(read(dir / "b.txt") == "last");
  fs::remove_all(dir);
}

TEST_CASE("file writer: the first failure is rethrown and later jobs are dropped",
          "[file_writer]") {
  FileWriter files(8);
  std::promise<void> release;
  std::shared_future<void> gate = release.get_future().share();
  bool ran_after = false;
  // The first job holds the writer until the failing job and one after it are queued.
  files.queue([gate] { gate.wait(); });
  files.queue([] { throw mice::InputError("out/latest.json", "write failed"); });
  files.queue([&ran_after] { ran_after = true; });
  release.set_value();
  CHECK_THROWS_WITH(files.finish(), Catch::Contains("out/latest.json"));
  CHECK_FALSE(ran_after);
  // Reported once; the writer keeps working afterwards.
  bool ran = false;
  files.queue([&ran] { ran = true; });
  CHECK_NOTHROW(files.finish());
  CHECK(ran);
  // A write into a folder that does not exist fails the same way.
  files.write("/nonexistent-mice-folder/x.json", "{}");
  CHECK_THROWS_AS(files.finish(), mice::InputError);
}
