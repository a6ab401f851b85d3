// Reading JSON files with precise error messages, and atomic file writes.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>

namespace mice {

using Json = nlohmann::json;

/// Largest JSON file read_json_file accepts: 256 MiB (a 1e7-step checkpoint is about
/// 1 MB, the largest model files tens of MB).
inline constexpr std::size_t kMaxJsonFileBytes = std::size_t{256} << 20;

/// A number as JSON that keeps inf apart from NaN: finite values as numbers, +inf, -inf
/// and NaN as the strings "inf", "-inf" and "nan" (JSON has no such numbers, and
/// nlohmann::json would write each of them as null).
Json json_number(double v);

/// Reads and parses a JSON file. Throws InputError naming the file and, for a
/// syntax error, the line and column (a truncated file reports "unexpected end"); for a
/// key repeated within one object, the key and its path; for a number beyond the range
/// of a double (1e400), the number; for a file over kMaxJsonFileBytes, the limit
/// (checked while reading, so /dev/zero is refused too).
Json read_json_file(const std::string& path);

/// Parses JSON text as read_json_file does (duplicate keys, numbers beyond a double and
/// syntax errors refused with line:column), naming `path` in its messages. The entry
/// point of the fuzz targets (fuzz/).
Json parse_json(const std::string& text, const std::string& path);

/// Writes `content` to `path` atomically and durably: a temporary file in the same
/// folder is written, fsynced and renamed over `path`, then the folder is fsynced, so
/// readers never see a partial file and a crash leaves the old or the new content.
/// Throws InputError when the folder cannot be written.
void write_file_atomic(const std::string& path, const std::string& content);

/// The integrity check of a JSON document: "fnv1a64:" and the 16 hex digits of the 64-bit
/// FNV-1a hash (Fowler, Noll, Vo) of its compact text, `dump()`, with any top-level member
/// "checksum" left out. nlohmann's dump is canonical (keys sorted, numbers in their
/// shortest round-trip form), so a document read back from that text hashes the same.
std::string json_checksum(const Json& j);

/// Adds "checksum" (json_checksum) to the object `j` and returns its compact text.
std::string dump_with_checksum(Json& j);

/// Checks an object's "checksum" member, when it has one, against its content; throws
/// InputError("where.checksum", ...) when they differ. Returns whether it had one.
bool verify_checksum(const Json& j, const std::string& where);

/// Joins a location and a field name as "where.key" (just "key" when `where` is empty).
std::string field_name(const std::string& where, const std::string& key);

/// The member `key` of `j`; throws InputError(where, "expected a JSON object") when `j` is
/// not an object and InputError("where.key", "missing field") when the member is absent.
const Json& json_member(const Json& j, const std::string& key, const std::string& where);

/// Returns the value at `key` of object `j` as type T, or throws InputError
/// naming `where.key` when it is missing or has the wrong type.
template <typename T>
T json_get(const Json& j, const std::string& key, const std::string& where);

}  // namespace mice
