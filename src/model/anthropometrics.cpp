#include "armrehab/model/anthropometrics.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace armrehab::model {
namespace {

Segment make_segment(const SegmentFractions& f, double body_mass, double height) {
  Segment s;
  s.mass = f.mass * body_mass;
  s.length = f.length * height;
  s.com = f.com * s.length;
  // I = m (k L)^2 for each principal axis; z is the long axis.
  const double transverse = s.mass * std::pow(f.gyration * s.length, 2);
  const double longitudinal = s.mass * std::pow(f.gyration_long * s.length, 2);
  s.inertia = Vec3(transverse, transverse, longitudinal);
  return s;
}

}  // namespace

Anthropometrics anthropometrics(double body_mass, double height) {
  if (!(body_mass >= 20.0 && body_mass <= 250.0)) {
    throw std::invalid_argument("body mass " + std::to_string(body_mass) +
                                " kg is outside [20, 250] kg");
  }
  if (!(height >= 1.0 && height <= 2.3)) {
    throw std::invalid_argument("height " + std::to_string(height) + " m is outside [1.0, 2.3] m");
  }
  Anthropometrics a;
  a.body_mass = body_mass;
  a.height = height;
  a.upper_arm = make_segment(kUpperArmFractions, body_mass, height);
  a.forearm = make_segment(kForearmFractions, body_mass, height);
  a.hand = make_segment(kHandFractions, body_mass, height);
  return a;
}

double forearm_hand_mass(const Anthropometrics& a) { return a.forearm.mass + a.hand.mass; }

double forearm_hand_com(const Anthropometrics& a) {
  // Mass-weighted mean of the two centres along the forearm axis.
  const double hand_com = a.forearm.length + a.hand.com;
  return (a.forearm.mass * a.forearm.com + a.hand.mass * hand_com) / forearm_hand_mass(a);
}

}  // namespace armrehab::model
