#include "lib/json_io.hpp"

#include <unistd.h>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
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

Json read_json_file(const std::string& path) {
  // Read the whole file; a missing or unreadable file is a user error.
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file (missing or unreadable)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();

  // Parse, turning the parser's byte offset into line:column.
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    const auto [line, column] = line_column(text, e.byte == 0 ? 0 : e.byte - 1);
    std::string reason = e.what();
    const auto pos = reason.find("syntax error");
    if (pos != std::string::npos) reason = reason.substr(pos);
    throw InputError(path + ":" + std::to_string(line) + ":" + std::to_string(column),
                     "invalid JSON (" + reason + ")");
  }
}

void write_file_atomic(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const fs::path tmp = dir / fmt::format(".{}.tmp.{}", target.filename().string(), getpid());

  // Write and flush the temporary file, then rename it over the target.
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path, "cannot write to folder " + dir.string());
    out << content;
    out.flush();
    if (!out) {
      std::error_code ignored;
      fs::remove(tmp, ignored);
      throw InputError(path, "write failed");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(path, "cannot rename temporary file into place");
  }
}

template <typename T>
T json_get(const Json& j, const std::string& key, const std::string& where) {
  const std::string name = where.empty() ? key : where + "." + key;
  if (!j.is_object()) throw InputError(where, "expected a JSON object");
  const auto it = j.find(key);
  if (it == j.end()) throw InputError(name, "missing field");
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
