// Vectors of doubles to and from JSON arrays, with errors that name the field.
#pragma once

#include <string>

#include "lib/json_io.hpp"
#include "lib/types.hpp"

namespace mice::nn {

/// A JSON array holding the entries of `v`. nlohmann writes the shortest decimal
/// that reads back to the same double, so a round trip is bit-exact.
Json vec_to_json(const Eigen::Ref<const Vec>& v);

/// Reads the array `j[key]` as a vector of finite doubles. Throws InputError naming
/// `where.key` (or `where.key[i]` for a bad entry) when the field is missing, is not
/// an array, holds a non-number or non-finite value, or, when `expected_size >= 0`,
/// has a length other than `expected_size`.
Vec json_to_vec(const Json& j, const std::string& key, const std::string& where,
                Index expected_size = -1);

/// The bytes of `n` doubles as one base64 string: exact, about 11 characters per number
/// (half of the decimal form), for the large arrays of checkpoints. Little-endian IEEE 754,
/// the layout of every platform the toolkit builds on.
std::string pack_doubles(const double* data, Index n);

/// Reads the string `j[key]` written by pack_doubles into a vector of `expected_size`
/// finite doubles (any length when negative). Throws InputError naming `where.key` when the
/// field is missing, is not base64 of whole doubles, has another length or holds a
/// non-finite value.
Vec unpack_doubles(const Json& j, const std::string& key, const std::string& where,
                   Index expected_size = -1);

/// Reads `j[key]` as an integer >= `min_value`; throws InputError naming `where.key`.
Index json_to_index(const Json& j, const std::string& key, const std::string& where,
                    Index min_value);

/// Reads `j[key]` as a finite double; throws InputError naming `where.key`.
double json_to_double(const Json& j, const std::string& key, const std::string& where);

/// "where.key" (lib/json_io.hpp).
using mice::field_name;

}  // namespace mice::nn
