#include "codec.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace armrehab::store::detail {

static_assert(std::numeric_limits<double>::is_iec559 && sizeof(double) == 8,
              "the sample blobs hold IEEE-754 binary64 values");
static_assert(std::endian::native == std::endian::little || std::endian::native == std::endian::big,
              "mixed-endian hosts are not supported");

namespace {

using Json = nlohmann::json;

// A double as JSON: a number if finite, else one of the strings "NaN", "Infinity", "-Infinity".
Json number_to_json(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  return v;
}

double number_from_json(const Json& j, const std::string& where) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const auto& s = j.get_ref<const std::string&>();
    if (s == "NaN") return std::numeric_limits<double>::quiet_NaN();
    if (s == "Infinity") return std::numeric_limits<double>::infinity();
    if (s == "-Infinity") return -std::numeric_limits<double>::infinity();
  }
  throw std::runtime_error(where + ": " + j.dump() + " is not a number, \"NaN\", \"Infinity\" or \"-Infinity\"");
}

Json parse(const std::string& text, const std::string& what) {
  try {
    return Json::parse(text.empty() ? std::string("{}") : text);
  } catch (const Json::exception& e) {
    throw std::runtime_error(what + " is not valid JSON: " + e.what());
  }
}

}  // namespace

std::vector<unsigned char> encode_float64_le(const std::vector<double>& samples) {
  std::vector<unsigned char> out(samples.size() * 8);
  if constexpr (std::endian::native == std::endian::little) {
    if (!samples.empty()) std::memcpy(out.data(), samples.data(), out.size());
  } else {
    // Byte b of sample i is bits 8b..8b+7 of its binary64 pattern.
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const auto u = std::bit_cast<std::uint64_t>(samples[i]);
      for (int b = 0; b < 8; ++b) out[8 * i + b] = static_cast<unsigned char>(u >> (8 * b));
    }
  }
  return out;
}

void float64_le_to_native(double* samples, std::size_t n) {
  if constexpr (std::endian::native == std::endian::big) {
    // Byte b of the blob's sample i is bits 8b..8b+7 of its binary64 pattern.
    for (std::size_t i = 0; i < n; ++i) {
      unsigned char bytes[8];
      std::memcpy(bytes, &samples[i], 8);
      std::uint64_t u = 0;
      for (int b = 0; b < 8; ++b) u |= static_cast<std::uint64_t>(bytes[b]) << (8 * b);
      samples[i] = std::bit_cast<double>(u);
    }
  } else {
    (void)samples;
    (void)n;
  }
}

std::string metrics_to_json(const std::map<std::string, double>& metrics) {
  Json j = Json::object();
  for (const auto& [name, value] : metrics) j[name] = number_to_json(value);
  return j.dump();
}

std::map<std::string, double> metrics_from_json(const std::string& text) {
  const Json j = parse(text, "metrics_json");
  if (!j.is_object()) throw std::runtime_error("metrics_json is not a JSON object");
  std::map<std::string, double> out;
  for (const auto& [name, value] : j.items()) out[name] = number_from_json(value, "metrics_json." + name);
  return out;
}

std::string array_to_json(const std::vector<double>& values) {
  Json j = Json::array();
  for (double v : values) j.push_back(number_to_json(v));
  return j.dump();
}

std::vector<double> array_from_json(const std::string& text) {
  const Json j = parse(text, "gain array");
  if (!j.is_array()) throw std::runtime_error("gain array is not a JSON array: " + text);
  std::vector<double> out;
  out.reserve(j.size());
  for (const auto& v : j) out.push_back(number_from_json(v, "gain array"));
  return out;
}

void check_json_object(const std::string& text, const std::string& what) {
  Json j;
  try {
    j = parse(text, what);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  if (!j.is_object()) throw std::invalid_argument(what + " must be a JSON object, got " + text);
}

bool json_equal(const std::string& a, const std::string& b) {
  return parse(a, "JSON") == parse(b, "JSON");
}

}  // namespace armrehab::store::detail
