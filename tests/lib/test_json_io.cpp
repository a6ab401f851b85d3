// JSON reading with positions, atomic writes, typed field access.
// Source: lib/json_io.cpp.
#include <catch2/catch.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "lib/error.hpp"
#include "lib/json_io.hpp"
#include "lib/rng.hpp"

using namespace mice;
namespace fs = std::filesystem;

namespace {
fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("mice_lib_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST_CASE("syntax errors report line and column", "[json]") {
  const fs::path d = fresh_dir("syntax");
  const std::string path = (d / "bad.json").string();
  {
    std::ofstream out(path);
    out << "{\n  \"a\": 1,\n  \"b\": ]\n}\n";
  }
  CHECK_THROWS_WITH(read_json_file(path),
                    Catch::Contains(path + ":3:8") && Catch::Contains("invalid JSON"));
  fs::remove_all(d);
}

TEST_CASE("duplicate keys, numbers beyond a double and oversized input are refused", "[json]") {
  const fs::path d = fresh_dir("refused");
  auto write = [&](const std::string& name, const std::string& text) {
    const std::string path = (d / name).string();
    std::ofstream(path) << text;
    return path;
  };
  // a key twice in one object: named with its path; the same key in two objects is fine
  const std::string dup =
      write("dup.json", R"({"params": {"gamma": 0.99, "lam": 1, "gamma": 0.5}})");
  CHECK_THROWS_WITH(read_json_file(dup),
                    Catch::Contains(dup + ": params") && Catch::Contains("duplicate key 'gamma'"));
  const std::string top = write("top.json", R"({"a": 1, "a": 2})");
  CHECK_THROWS_WITH(read_json_file(top), Catch::Contains("duplicate key 'a'"));
  const std::string ok =
      write("ok.json", R"({"x": {"a": 1}, "y": {"a": 2}, "z": [{"a": 1}, {"a": 2}]})");
  CHECK(read_json_file(ok).at("y").at("a") == 2);
  // 1e400 overflows a double
  const std::string big = write("big.json", R"({"lr": 1e400})");
  CHECK_THROWS_WITH(read_json_file(big),
                    Catch::Contains(big) && Catch::Contains("number overflow parsing '1e400'"));
  CHECK_THROWS_AS(read_json_file(big), InputError);
  // a device without a size: refused at the cap, not read to exhaustion
  if (fs::exists("/dev/zero"))
    CHECK_THROWS_WITH(read_json_file("/dev/zero"), Catch::Contains("limit for a JSON input"));
  fs::remove_all(d);
}

TEST_CASE("json_get of an integer refuses fractions and values beyond 64 bits", "[json]") {
  const Json j = Json::parse(R"({"version": 1.5, "epoch": 9223372036854775808, "ok": 3})");
  CHECK(json_get<std::int64_t>(j, "ok", "ckpt") == 3);
  CHECK_THROWS_WITH(json_get<std::int64_t>(j, "version", "ckpt"),
                    Catch::Contains("ckpt.version") && Catch::Contains("expected an integer"));
  CHECK_THROWS_WITH(json_get<std::int64_t>(j, "epoch", "ckpt"),
                    Catch::Contains("ckpt.epoch") && Catch::Contains("out of range"));
}

TEST_CASE("atomic writes replace the file and leave no temporary behind", "[json]") {
  const fs::path d = fresh_dir("atomic");
  const std::string path = (d / "out.json").string();
  write_file_atomic(path, "first");
  write_file_atomic(path, "second");
  std::ifstream in(path);
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(content == "second");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(d)) entries += e.is_regular_file();
  CHECK(entries == 1);
  CHECK_THROWS_AS(write_file_atomic((d / "no" / "such" / "dir.json").string(), "x"), InputError);
  fs::remove_all(d);
}

TEST_CASE("json_get names the missing or mistyped field", "[json]") {
  const Json j = Json::parse(R"({"gamma": 0.9, "name": "x"})");
  CHECK(json_get<double>(j, "gamma", "cfg") == 0.9);
  CHECK_THROWS_WITH(json_get<double>(j, "delta", "cfg"),
                    Catch::Contains("cfg.delta") && Catch::Contains("missing"));
  CHECK_THROWS_WITH(json_get<double>(j, "name", "cfg"),
                    Catch::Contains("cfg.name") && Catch::Contains("wrong type"));
}

TEST_CASE("derived seeds are distinct and reproducible", "[rng]") {
  std::vector<std::uint64_t> seeds;
  for (std::uint64_t s = 0; s < 64; ++s) seeds.push_back(derive_seed(7, s));
  std::sort(seeds.begin(), seeds.end());
  CHECK(std::adjacent_find(seeds.begin(), seeds.end()) == seeds.end());
  CHECK(derive_seed(7, 3) == derive_seed(7, 3));
  CHECK(derive_seed(7, 3) != derive_seed(8, 3));
}

TEST_CASE("json_checksum is FNV-1a 64 of the canonical text, stable across a round trip",
          "[json]") {
  // FNV-1a written out here; its published vector for "a" is af63dc4c8601ec8c.
  const auto fnv = [](const std::string& text) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (const unsigned char c : text) h = (h ^ c) * 0x100000001b3ull;
    return h;
  };
  REQUIRE(fnv("a") == 0xaf63dc4c8601ec8cull);
  Json j = Json::parse(R"({"w": [0.1, -2.5e-17, 3], "name": "x", "n": 7})");
  const std::string expected = fmt::format("fnv1a64:{:016x}", fnv(j.dump()));
  CHECK(json_checksum(j) == expected);
  // With the member: the same value, which the member itself does not enter.
  const std::string text = dump_with_checksum(j);
  CHECK(j.at("checksum") == expected);
  const Json back = parse_json(text, "doc");
  CHECK(json_checksum(back) == expected);
  CHECK(verify_checksum(back, "doc"));
  // Any change of content is seen; a document without the member passes unchecked.
  Json edited = back;
  edited["w"][0] = 0.10000000000000002;
  CHECK_THROWS_WITH(verify_checksum(edited, "doc"),
                    Catch::Contains("doc.checksum: does not match"));
  edited = back;
  edited["checksum"] = 5;
  CHECK_THROWS_AS(verify_checksum(edited, "doc"), InputError);
  edited.erase("checksum");
  CHECK_FALSE(verify_checksum(edited, "doc"));
}
