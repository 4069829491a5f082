#pragma once
// The outer tick's set-points from a joint-space path: q_r(t), dq_r(t) = path(t).

#include "armrehab/control/joint_path.hpp"
#include "armrehab/rt/planner.hpp"

namespace armrehab::protocol {

class PathPlanner final : public rt::Planner {
 public:
  explicit PathPlanner(const control::JointPath& path) : path_(path) {}
  void reset(const VecN& q0) override { (void)q0; }
  void update(double t, VecN& q_r, VecN& dq_r) override { path_.sample(t, q_r, dq_r); }

 private:
  const control::JointPath& path_;
};

}  // namespace armrehab::protocol
