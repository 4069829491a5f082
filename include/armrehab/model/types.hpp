#pragma once
// Shared numeric types. Vectors sized at run time but bounded, so that they never touch the heap.

#include <Eigen/Core>

namespace armrehab {

constexpr int kMaxDof = 6;  // largest actuated chain handled (ABLE: 4, EMU: 3, arm: 4)

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using VecN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDof, 1>;
using MatN = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxDof>;
using Mat3N = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxDof>;

constexpr double kPi = 3.14159265358979323846;
constexpr double deg2rad(double d) { return d * kPi / 180.0; }
constexpr double rad2deg(double r) { return r * 180.0 / kPi; }

}  // namespace armrehab
