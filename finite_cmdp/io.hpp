// The CMDP and policy JSON file formats (docs/cmdp_format.md).
#pragma once

#include <string>

#include "finite_cmdp/model.hpp"
#include "lib/json_io.hpp"

namespace mice::cmdp {

/// Format tag and version written into and required in model files.
inline constexpr const char* kModelFormat = "mice-cmdp";
inline constexpr const char* kPolicyFormat = "mice-policy";
inline constexpr int kFormatVersion = 1;

/// Builds a model from its JSON form, validating every field. Errors name `where`
/// (the file) and the field and position, e.g. "m.json: transitions[7][3]: ...".
Cmdp model_from_json(const Json& j, const std::string& where = "");

/// The JSON form of a model (transitions as a sparse list of [s, a, s', p]).
Json model_to_json(const Cmdp& m);

/// Reads and validates a model file.
Cmdp load_model(const std::string& path);

/// Validates and writes a model file atomically.
void save_model(const Cmdp& m, const std::string& path);

/// Builds a policy for model `m` from its JSON form, validating it against m's sizes
/// (rows are distributions). Errors name `where` and the field.
Policy policy_from_json(const Cmdp& m, const Json& j, const std::string& where = "");

/// Reads a policy file for model `m` and validates it against m's sizes.
Policy load_policy(const Cmdp& m, const std::string& path);

/// The JSON form of a policy.
Json policy_to_json(const Policy& pi);

/// An S x A table given as a JSON array of S arrays of A finite numbers; throws InputError
/// naming `where`, the row and the column.
RowMat table_from_json(const Json& j, Index S, Index A, const std::string& where);

}  // namespace mice::cmdp
