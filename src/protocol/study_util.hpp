#pragma once
// Small helpers shared by the studies' sources (private to the protocol layer).

#include <cstdio>
#include <string>
#include <vector>

#include "armrehab/model/anthropometrics.hpp"
#include "armrehab/model/chain_ik.hpp"
#include "armrehab/protocol/subjects.hpp"

namespace armrehab::protocol::detail {

// printf-style text of one number, for claim values.
inline std::string fmt(const char* f, double v) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

// Three numbers of a configuration list as a vector (the list's length is checked on reading).
inline Vec3 vec3(const std::vector<double>& v) { return Vec3(v[0], v[1], v[2]); }

// The subject's shoulder-wrist chain from their anthropometrics: upper arm, then the wrist at the
// forearm's length (the task point of model::chain_ik).
inline model::ChainGeometry wrist_chain(const SubjectSpec& subject) {
  const model::Anthropometrics a = model::anthropometrics(subject.body_mass, subject.height);
  model::ChainGeometry g;
  g.l_ua = a.upper_arm.length;
  g.t_f = Vec3(0, 0, -a.forearm.length);
  return g;
}

}  // namespace armrehab::protocol::detail
