// Reading JSON files with precise error messages, and atomic file writes.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace mice {

using Json = nlohmann::json;

/// Reads and parses a JSON file. Throws InputError naming the file and, for a
/// syntax error, the line and column (a truncated file reports "unexpected end").
Json read_json_file(const std::string& path);

/// Writes `content` to `path` atomically: a temporary file in the same folder is
/// written, flushed and renamed over `path`, so readers never see a partial file.
/// Throws InputError when the folder cannot be written.
void write_file_atomic(const std::string& path, const std::string& content);

/// Returns the value at `key` of object `j` as type T, or throws InputError
/// naming `where.key` when it is missing or has the wrong type.
template <typename T>
T json_get(const Json& j, const std::string& key, const std::string& where);

}  // namespace mice
