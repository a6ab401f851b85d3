#include <fmt/format.h>

#include "lib/nn/json_vec.hpp"

#include <cmath>
#include <cstring>

#include "lib/error.hpp"

namespace mice::nn {

Json vec_to_json(const Eigen::Ref<const Vec>& v) {
  Json out = Json::array();
  for (Index i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}

Vec json_to_vec(const Json& j, const std::string& key, const std::string& where,
                Index expected_size) {
  const std::string name = field_name(where, key);
  const Json* it = &json_member(j, key, where);
  if (!it->is_array()) {
    throw InputError(name,
                     "expected an array of numbers (found " + std::string(it->type_name()) + ")");
  }
  const Index n = static_cast<Index>(it->size());
  if (expected_size >= 0 && n != expected_size) {
    throw InputError(
        name, "expected " + std::to_string(expected_size) + " entries, found " + std::to_string(n));
  }

  // Every entry must be a finite number.
  Vec v(n);
  for (Index i = 0; i < n; ++i) {
    const Json& e = (*it)[static_cast<std::size_t>(i)];
    if (!e.is_number()) {
      throw InputError(name + "[" + std::to_string(i) + "]",
                       "expected a number (found " + std::string(e.type_name()) + ")");
    }
    v[i] = e.get<double>();
    if (!std::isfinite(v[i])) throw InputError(name + "[" + std::to_string(i) + "]", "not finite");
  }
  return v;
}

Index json_to_index(const Json& j, const std::string& key, const std::string& where,
                    Index min_value) {
  const std::string name = field_name(where, key);
  const Index value = json_get<std::int64_t>(j, key, where);
  if (!j.at(key).is_number_integer()) throw InputError(name, "expected an integer");
  if (value < min_value) throw InputError(name, "must be >= " + fmt::format("{}", min_value));
  return value;
}

double json_to_double(const Json& j, const std::string& key, const std::string& where) {
  const double value = json_get<double>(j, key, where);
  if (!std::isfinite(value)) throw InputError(field_name(where, key), "not finite");
  return value;
}

namespace {
constexpr char kBase64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

int base64_value(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}
}  // namespace

std::string pack_doubles(const double* data, Index n) {
  // Three bytes to four characters, '=' padding at the end.
  const auto* bytes = reinterpret_cast<const unsigned char*>(data);
  const std::size_t len = static_cast<std::size_t>(n) * sizeof(double);
  std::string out;
  out.reserve((len + 2) / 3 * 4);
  for (std::size_t i = 0; i < len; i += 3) {
    const std::uint32_t b0 = bytes[i], b1 = i + 1 < len ? bytes[i + 1] : 0,
                        b2 = i + 2 < len ? bytes[i + 2] : 0;
    const std::uint32_t w = (b0 << 16) | (b1 << 8) | b2;
    out += kBase64[(w >> 18) & 63];
    out += kBase64[(w >> 12) & 63];
    out += i + 1 < len ? kBase64[(w >> 6) & 63] : '=';
    out += i + 2 < len ? kBase64[w & 63] : '=';
  }
  return out;
}

Vec unpack_doubles(const Json& j, const std::string& key, const std::string& where,
                   Index expected_size) {
  const std::string name = field_name(where, key);
  const Json* it = &json_member(j, key, where);
  if (!it->is_string()) throw InputError(name, "expected a base64 string of doubles");
  const std::string& text = it->get_ref<const std::string&>();
  if (text.size() % 4 != 0) throw InputError(name, "not base64 (length not a multiple of 4)");

  // Four characters to three bytes; padding only at the end.
  std::vector<unsigned char> bytes;
  bytes.reserve(text.size() / 4 * 3);
  for (std::size_t i = 0; i < text.size(); i += 4) {
    int v[4];
    int pad = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = text[i + static_cast<std::size_t>(k)];
      const bool last = i + 4 == text.size();
      if (c == '=' && last && k >= 2 && (k == 3 || text[i + 3] == '=')) {
        v[k] = 0;
        ++pad;
        continue;
      }
      v[k] = base64_value(c);
      if (v[k] < 0 || pad > 0)
        throw InputError(name, "not base64 (character " + std::to_string(i + k) + ")");
    }
    const std::uint32_t w = (std::uint32_t(v[0]) << 18) | (std::uint32_t(v[1]) << 12) |
                            (std::uint32_t(v[2]) << 6) | std::uint32_t(v[3]);
    bytes.push_back(static_cast<unsigned char>(w >> 16));
    if (pad < 2) bytes.push_back(static_cast<unsigned char>((w >> 8) & 255));
    if (pad < 1) bytes.push_back(static_cast<unsigned char>(w & 255));
  }
  if (bytes.size() % sizeof(double) != 0)
    throw InputError(name, "does not hold a whole number of doubles");
  const Index n = static_cast<Index>(bytes.size() / sizeof(double));
  if (expected_size >= 0 && n != expected_size)
    throw InputError(
        name, "has " + std::to_string(n) + " numbers, expected " + std::to_string(expected_size));
  Vec out(n);
  if (n > 0) std::memcpy(out.data(), bytes.data(), bytes.size());
  for (Index i = 0; i < n; ++i)
    if (!std::isfinite(out[i]))
      throw InputError(name + "[" + std::to_string(i) + "]", "is not a finite number");
  return out;
}

}  // namespace mice::nn
