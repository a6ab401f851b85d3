#include "lib/json_io.hpp"

#include <cerrno>
#include <cmath>
#include <cstdint>

#include <fcntl.h>
#include <unistd.h>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <type_traits>
#include <vector>

#include <fmt/format.h>

#include "lib/error.hpp"

namespace mice {

namespace {

// Converts a byte offset into a 1-based line and column of `text`.
std::pair<std::size_t, std::size_t> line_column(const std::string& text, std::size_t offset) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}

}  // namespace

Json json_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

Json read_json_file(const std::string& path) {
  // Read the whole file, refusing one larger than the cap before holding it (a device
  // such as /dev/zero has no size, so the cap is enforced while reading).
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, fmt::format("cannot open file: {}", std::strerror(errno)));
  std::string text;
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxJsonFileBytes)
      throw InputError(path, fmt::format("is larger than {} bytes, the limit for a JSON input",
                                         kMaxJsonFileBytes));
  }
  return parse_json(text, path);
}

Json parse_json(const std::string& text, const std::string& path) {
  // Parse; a key repeated in one object is refused (naming it and its path), as is a
  // number beyond the range of a double; the parser's byte offset becomes line:column.
  std::vector<std::set<std::string>> seen;
  std::vector<std::string> names;
  auto callback = [&](int depth, Json::parse_event_t event, Json& parsed) {
    switch (event) {
      case Json::parse_event_t::object_start:
        seen.emplace_back();
        names.resize(static_cast<std::size_t>(depth) + 1);
        break;
      case Json::parse_event_t::object_end:
        if (!seen.empty()) seen.pop_back();
        break;
      case Json::parse_event_t::key: {
        const std::string key = parsed.get<std::string>();
        names.resize(static_cast<std::size_t>(depth));
        if (!seen.empty() && !seen.back().insert(key).second) {
          std::string at;
          for (const std::string& n : names)
            if (!n.empty()) at += (at.empty() ? "" : ".") + n;
          throw InputError(path + (at.empty() ? "" : ": " + at), "duplicate key '" + key + "'");
        }
        names.push_back(key);
        break;
      }
      default:
        break;
    }
    return true;
  };
  try {
    return Json::parse(text, callback);
  } catch (const Json::parse_error& e) {
    const auto [line, column] = line_column(text, e.byte == 0 ? 0 : e.byte - 1);
    std::string reason = e.what();
    const auto pos = reason.find("syntax error");
    if (pos != std::string::npos) reason = reason.substr(pos);
    throw InputError(path + ":" + std::to_string(line) + ":" + std::to_string(column),
                     "invalid JSON (" + reason + ")");
  } catch (const Json::out_of_range& e) {
    // e.g. 1e400: "number overflow parsing '1e400'"
    std::string reason = e.what();
    const auto pos = reason.find("number overflow");
    throw InputError(path, (pos != std::string::npos ? reason.substr(pos) : reason) +
                               " (beyond the range of a double)");
  }
}

void write_file_atomic(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const fs::path tmp = dir / fmt::format(".{}.tmp.{}", target.filename().string(), getpid());

  // Write the temporary file and fsync it, rename it over the target, fsync the folder:
  // after a crash the target is the old or the new content, never a torn one.
  // A symbolic link is refused rather than replaced by a file (the rename would put the
  // file where the link was and leave its target as it was).
  std::error_code ec;
  if (fs::is_symlink(target, ec))
    throw InputError(path, "is a symbolic link; give the path of the file itself");
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw InputError(
        path, fmt::format("cannot write to folder {}: {}", dir.string(), std::strerror(errno)));
  std::size_t done = 0;
  int error = 0;
  while (error == 0 && done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n > 0)
      done += static_cast<std::size_t>(n);
    else
      error = n < 0 ? errno : ENOSPC;
  }
  if (error == 0 && ::fsync(fd) != 0) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error != 0) {
    fs::remove(tmp, ec);
    throw InputError(path, fmt::format("write failed: {}", std::strerror(error)));
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(path, "cannot rename temporary file into place: " + ec.message());
  }
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

std::string json_checksum(const Json& j) {
  // FNV-1a, 64 bits: offset basis 14695981039346656037, prime 1099511628211.
  std::uint64_t h = 14695981039346656037ull;
  const auto add = [&h](const std::string& text) {
    for (const unsigned char c : text) {
      h ^= c;
      h *= 1099511628211ull;
    }
  };
  if (j.is_object() && j.contains("checksum")) {
    Json copy = j;
    copy.erase("checksum");
    add(copy.dump());
  } else {
    add(j.dump());
  }
  return fmt::format("fnv1a64:{:016x}", h);
}

std::string dump_with_checksum(Json& j) {
  j.erase("checksum");
  j["checksum"] = json_checksum(j);
  return j.dump();
}

bool verify_checksum(const Json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("checksum")) return false;
  const Json& c = j.at("checksum");
  if (!c.is_string() || c.get<std::string>() != json_checksum(j))
    throw InputError(field_name(where, "checksum"),
                     "does not match the content (the file was damaged or edited after it "
                     "was written)");
  return true;
}

std::string field_name(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}

const Json& json_member(const Json& j, const std::string& key, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "expected a JSON object");
  const auto it = j.find(key);
  if (it == j.end()) throw InputError(field_name(where, key), "missing field");
  return *it;
}

template <typename T>
T json_get(const Json& j, const std::string& key, const std::string& where) {
  const std::string name = field_name(where, key);
  const Json* it = &json_member(j, key, where);
  // Integers are never truncated (1.5) or wrapped (2^63 and above).
  if constexpr (std::is_same_v<T, std::int64_t>) {
    if (!it->is_number_integer())
      throw InputError(name, "expected an integer, found " + it->dump());
    if (it->is_number_unsigned() &&
        it->template get<std::uint64_t>() >
            static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      throw InputError(name, it->dump() + " is out of range for a 64-bit integer");
  }
  try {
    return it->template get<T>();
  } catch (const Json::exception&) {
    throw InputError(name, "wrong type (found " + std::string(it->type_name()) + ")");
  }
}

template double json_get<double>(const Json&, const std::string&, const std::string&);
template std::int64_t json_get<std::int64_t>(const Json&, const std::string&, const std::string&);
template std::string json_get<std::string>(const Json&, const std::string&, const std::string&);
template bool json_get<bool>(const Json&, const std::string&, const std::string&);
template std::vector<double> json_get<std::vector<double>>(const Json&, const std::string&,
                                                           const std::string&);

}  // namespace mice
