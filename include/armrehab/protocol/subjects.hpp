#pragma once
// A study's virtual subjects: listed one by one in the configuration, or drawn from a seeded
// distribution of body mass and height.

#include <cstdint>
#include <string>
#include <vector>

#include "armrehab/protocol/config.hpp"

namespace armrehab::protocol {

struct SubjectSpec {
  std::string name;        // "S1", ...
  double body_mass = 75;   // [kg]
  double height = 1.75;    // [m]
  double motor_noise = 0;  // signal-dependent noise coefficient (used by the studies' subjects)
};

// `subjects:` either a list of {name, body_mass, height[, motor_noise]} or
// {count, seed, body_mass: {mean, sd, min, max}, height: {...}, motor_noise: {...}}; a count
// given on the command line (> 0) overrides the configuration's.
std::vector<SubjectSpec> read_subjects(const ConfigNode& subjects, int count_override = 0);
std::vector<std::string> subject_names(const std::vector<SubjectSpec>& subjects);

}  // namespace armrehab::protocol
