#pragma once
// Segment parameters of a human right arm from body mass and height (Winter 2009, after
// Dempster 1955 and Drillis & Contini 1966; longitudinal radii of gyration from de Leva 1996).
// Sources and the numbers themselves: docs/models.md.

#include "armrehab/model/types.hpp"

namespace armrehab::model {

// One rigid segment. Frame: origin at the proximal joint, long axis along -z.
struct Segment {
  double length = 0;   // proximal to distal joint [m]
  double mass = 0;     // [kg]
  double com = 0;      // centre of mass distance from the proximal joint, along the long axis [m]
  Vec3 inertia = Vec3::Zero();  // principal inertia about the centre of mass (x, y, z) [kg m^2]
};

struct Anthropometrics {
  double body_mass = 0;  // [kg]
  double height = 0;     // [m]
  Segment upper_arm;     // shoulder to elbow
  Segment forearm;       // elbow to wrist
  Segment hand;          // wrist to knuckle II; rigid with the forearm (splinted wrist)
};

// Table fractions (Winter 2009, table 4.1). Fractions of body mass, of height, of segment length.
struct SegmentFractions {
  double mass;           // of body mass
  double length;         // of height
  double com;            // of segment length, from the proximal end
  double gyration;       // transverse radius of gyration about the COM, of segment length
  double gyration_long;  // longitudinal radius of gyration about the COM, of segment length
};
inline constexpr SegmentFractions kUpperArmFractions{0.028, 0.186, 0.436, 0.322, 0.158};
inline constexpr SegmentFractions kForearmFractions{0.016, 0.146, 0.430, 0.303, 0.121};
// The hand's longitudinal radius: de Leva's longitudinal-to-sagittal ratio (0.401 / 0.628) times
// Winter's transverse radius, since de Leva's 0.401 refers to his shorter hand length.
inline constexpr SegmentFractions kHandFractions{0.006, 0.108, 0.506, 0.297, 0.297 * 0.401 / 0.628};

// A subject's right arm from body mass [kg] and height [m]. Throws std::invalid_argument unless
// 20 <= body_mass <= 250 and 1.0 <= height <= 2.3.
Anthropometrics anthropometrics(double body_mass, double height);

// Centre of mass of forearm plus hand from the elbow [m], and their total mass [kg].
double forearm_hand_mass(const Anthropometrics& a);
double forearm_hand_com(const Anthropometrics& a);

}  // namespace armrehab::model
