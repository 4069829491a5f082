#pragma once
// The seam through which a virtual subject moves the simulated arm: called once per plant step
// with the plant's output, it returns the subject's joint torques. Implemented in human/.

#include "armrehab/sim/plant.hpp"

namespace armrehab::sim {

class ArmDriver {
 public:
  virtual ~ArmDriver() = default;
  // Real-time safe. Subject joint torques [N m] for the step that starts at out.t.
  virtual Vec4 torque(const PlantOutput& out) = 0;
};

}  // namespace armrehab::sim
