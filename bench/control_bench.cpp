// One inner-tick update of the EMU's laws: the transparent law (compensation only) against the
// arm-weight support (compensation, the wrist's kinematics and Jacobian, the posture check and
// eq. 3). Read the ratio of the two times.
#include <benchmark/benchmark.h>

#include "armrehab/control/arm_support.hpp"
#include "armrehab/control/joint_impedance.hpp"
#include "armrehab/model/chain_ik.hpp"

namespace {

using namespace armrehab;

struct Setup {
  model::Anthropometrics body = model::anthropometrics(75, 1.75);
  model::SceneSpec spec = model::make_scene(model::RobotKind::kEmu, true, body);
  model::RobotModel emu = model::build_robot_model(model::ChainKind::kEmu, spec);
  control::ControlInput in;
  Setup() {
    in.q = (VecN(3) << 0.0, 0.9, 1.1).finished();
    in.dq = VecN::Zero(3);
    in.q_r = in.q;
    in.dq_r = in.dq;
    in.q_passive = VecN::Zero(3);
    model::RobotData d = model::make_data(emu);
    model::set_configuration(emu, d, in.q);
    model::set_passive(emu, d, Vec3::Zero());
    const Vec3 w = model::frame_position(emu, d, emu.site_ee);
    model::ChainGeometry g;
    g.l_ua = body.upper_arm.length;
    g.t_f = Vec3(0, 0, -body.forearm.length);
    in.elbow = {true, 0.0, model::chain_elbow(g, *model::chain_ik(g, w, 0.3))};
  }
};

void BM_TransparentUpdate(benchmark::State& state) {
  Setup s;
  control::JointImpedanceController c(control::transparent_params(3), "transparent");
  c.configure(s.emu);
  c.activate(s.in);
  VecN tau(3);
  for (auto _ : state) {
    s.in.t += 1e-4;
    c.update(s.in, tau);
    benchmark::DoNotOptimize(tau.data());
  }
}
BENCHMARK(BM_TransparentUpdate);

void BM_ArmSupportUpdate(benchmark::State& state) {
  Setup s;
  control::ArmSupportParams p;
  p.arm = control::arm_weight_params(s.body);
  p.lengths = control::arm_lengths(s.body);
  p.support = 1.0;
  control::ArmSupport c(p);
  c.configure(s.emu);
  c.activate(s.in);
  VecN tau(3);
  for (auto _ : state) {
    s.in.t += 1e-4;
    s.in.elbow.t_sample = s.in.t - 0.01;
    c.update(s.in, tau);
    benchmark::DoNotOptimize(tau.data());
  }
}
BENCHMARK(BM_ArmSupportUpdate);

}  // namespace

BENCHMARK_MAIN();
