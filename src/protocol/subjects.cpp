#include "armrehab/protocol/subjects.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace armrehab::protocol {
namespace {

struct Range {
  double mean, sd, min, max;
};

Range read_range(const ConfigNode& n, double lo, double hi) {
  n.only({"mean", "sd", "min", "max"});
  Range r;
  r.min = n.number("min", lo, hi);
  r.max = n.number("max", r.min, hi);
  r.mean = n.number("mean", r.min, r.max);
  r.sd = n.number("sd", 0, hi - lo);
  return r;
}

// Normal draw truncated to [min, max] by redrawing, with a Box-Muller on the 64-bit engine.
double draw(std::mt19937_64& rng, const Range& r) {
  for (int k = 0; k < 1000; ++k) {
    const double u1 = (static_cast<double>(rng()) + 0.5) / 18446744073709551616.0;
    const double u2 = (static_cast<double>(rng()) + 0.5) / 18446744073709551616.0;
    const double z = std::sqrt(-2 * std::log(u1)) * std::cos(6.283185307179586 * u2);
    const double v = r.mean + r.sd * z;
    if (v >= r.min && v <= r.max) return v;
  }
  return r.mean;
}

}  // namespace

std::vector<std::string> subject_names(const std::vector<SubjectSpec>& subjects) {
  std::vector<std::string> names;
  for (const auto& s : subjects) names.push_back(s.name);
  return names;
}

std::vector<SubjectSpec> read_subjects(const ConfigNode& n, int count_override) {
  std::vector<SubjectSpec> out;
  if (n.has("count")) {
    n.only({"count", "seed", "body_mass", "height", "motor_noise"});
    const int count = count_override > 0 ? count_override : n.integer("count", 1, 100);
    std::mt19937_64 rng(static_cast<std::uint64_t>(n.integer("seed", 0, 1 << 30)));
    const Range mass = read_range(n.child("body_mass"), 20, 250);
    const Range height = read_range(n.child("height"), 1.0, 2.3);
    const Range noise = n.has("motor_noise") ? read_range(n.child("motor_noise"), 0, 1) : Range{0, 0, 0, 0};
    for (int i = 0; i < count; ++i) {
      SubjectSpec s;
      s.name = "S" + std::to_string(i + 1);
      s.body_mass = draw(rng, mass);
      s.height = draw(rng, height);
      s.motor_noise = draw(rng, noise);
      out.push_back(s);
    }
    return out;
  }
  for (const ConfigNode& item : n.items()) {
    item.only({"name", "body_mass", "height", "motor_noise"});
    SubjectSpec s;
    s.name = item.text("name");
    s.body_mass = item.number("body_mass", 20, 250);
    s.height = item.number("height", 1.0, 2.3);
    s.motor_noise = item.has("motor_noise") ? item.number("motor_noise", 0, 1) : 0.0;
    for (const auto& other : out) {
      if (other.name == s.name) {
        throw std::invalid_argument(item.file() + ": " + item.path() + ".name = " + s.name +
                                    " is invalid: names must be unique");
      }
    }
    out.push_back(s);
  }
  if (count_override > 0) {
    if (count_override > static_cast<int>(out.size())) {
      throw std::invalid_argument(n.file() + ": --subjects " + std::to_string(count_override) +
                                  " is more than the " + std::to_string(out.size()) + " listed");
    }
    out.resize(count_override);
  }
  if (out.empty()) throw std::invalid_argument(n.file() + ": subjects: at least one is needed");
  return out;
}

}  // namespace armrehab::protocol
