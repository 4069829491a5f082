#include "armrehab/model/scene.hpp"

#include <cctype>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "armrehab/model/mjcf.hpp"

namespace armrehab::model {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

SceneSpec default_scene(RobotKind robot = RobotKind::kAble, bool with_arm = true) {
  return make_scene(robot, with_arm, anthropometrics(75, 1.75));
}

TEST(Render, SubstitutesEveryField) {
  const std::string out =
      render("t.xml", "<a x=\"${x}\" y=\"${y}\">${x}</a>", {{"x", "1.5"}, {"y", "two"}});
  EXPECT_EQ(out, "<a x=\"1.5\" y=\"two\">1.5</a>");
  EXPECT_EQ(render("t.xml", "no fields", {}), "no fields");
}

TEST(Render, MissingFieldThrowsNamingTheFileAndTheField) {
  try {
    render("arm.xml", "<body pos=\"${arm_base}\"/>", {{"other", "0"}});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "arm.xml")) << e.what();
    EXPECT_TRUE(contains(e.what(), "arm_base")) << e.what();
  }
}

TEST(Render, UnterminatedFieldThrowsNamingTheFile) {
  try {
    render("able.xml", "<body pos=\"${able_base\"/>", {{"able_base", "0 0 0"}});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "able.xml")) << e.what();
  }
}

TEST(Render, EveryEmbeddedModelRendersWithTheSceneParameters) {
  const TemplateParams params = template_params(default_scene());
  ASSERT_FALSE(embedded_models().empty());
  for (const EmbeddedFile& f : embedded_models()) {
    std::string out;
    EXPECT_NO_THROW(out = render(f.name, f.content, params)) << f.name;
    EXPECT_FALSE(contains(out, "${")) << f.name;
  }
}

TEST(Render, CompileErrorCarriesMujocosMessage) {
  EXPECT_THROW(compile("no_such_scene.xml", template_params(default_scene())), std::runtime_error);
}

TEST(MjcfNumber, RoundTripsExactly) {
  for (const double x : {0.1, 1.0 / 3.0, -2.5e-7, 0.186 * 1.75}) {
    EXPECT_EQ(std::stod(mjcf_number(x)), x);
  }
}

struct BadField {
  std::string name;                        // what the message must name
  std::function<void(SceneSpec&)> spoil;  // makes the spec invalid in that field
};

class ValidateRejects : public ::testing::TestWithParam<BadField> {};

TEST_P(ValidateRejects, BadFieldWithAMessageNamingIt) {
  SceneSpec spec = default_scene();
  GetParam().spoil(spec);
  try {
    validate(spec);
    FAIL() << "expected std::invalid_argument for " << GetParam().name;
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), GetParam().name)) << e.what();
    EXPECT_TRUE(contains(e.what(), "outside")) << e.what();
  }
  // compile_scene validates first.
  EXPECT_THROW(compile_scene(spec), std::invalid_argument);
}

const std::vector<BadField> kBadFields = {
    {"timestep", [](SceneSpec& s) { s.timestep = 0.01; }},
    {"timestep", [](SceneSpec& s) { s.timestep = 1e-6; }},
    {"timestep", [](SceneSpec& s) { s.timestep = kNan; }},
    {"timestep", [](SceneSpec& s) { s.timestep = -1e-4; }},
    {"able_misalignment", [](SceneSpec& s) { s.able_misalignment = Vec3(0.06, 0, 0); }},
    {"able_misalignment", [](SceneSpec& s) { s.able_misalignment = Vec3(0, kNan, 0); }},
    {"able_l_ua", [](SceneSpec& s) { s.able_l_ua = 0.1; }},
    {"able_l_ua", [](SceneSpec& s) { s.able_l_ua = kNan; }},
    {"able_l_fa", [](SceneSpec& s) { s.able_l_fa = 0.5; }},
    {"rod_tip", [](SceneSpec& s) { s.rod_tip = Vec3(kInf, 0, 0); }},
    {"emu_base", [](SceneSpec& s) { s.emu_base = Vec3(0, 0, kNan); }},
    {"emu_base", [](SceneSpec& s) { s.emu_base = Vec3(3, 0, 0); }},
    {"cuff_ua_fraction", [](SceneSpec& s) { s.cuff_ua_fraction = 1.0; }},
    {"cuff_fa_fraction", [](SceneSpec& s) { s.cuff_fa_fraction = kNan; }},
    {"arm_passive_stiffness", [](SceneSpec& s) { s.arm_passive_stiffness = -1; }},
    {"arm_passive_stiffness", [](SceneSpec& s) { s.arm_passive_stiffness = kNan; }},
    {"arm_passive_damping", [](SceneSpec& s) { s.arm_passive_damping = 10; }},
    {"cuff_ua.k_lin", [](SceneSpec& s) { s.cuff_ua.k_lin = 0.0; }},
    {"cuff_ua.k_lin", [](SceneSpec& s) { s.cuff_ua.k_lin = kNan; }},
    {"cuff_ua.d_lin", [](SceneSpec& s) { s.cuff_ua.d_lin = -1.0; }},
    {"cuff_fa.k_lin", [](SceneSpec& s) { s.cuff_fa.k_lin = 1e6; }},
    {"cuff_fa.k_rot", [](SceneSpec& s) { s.cuff_fa.k_rot = kInf; }},
    {"cuff_fa.d_rot", [](SceneSpec& s) { s.cuff_fa.d_rot = kNan; }},
    {"splint.k_lin", [](SceneSpec& s) { s.splint.k_lin = -4000.0; }},
    {"splint.d_lin", [](SceneSpec& s) { s.splint.d_lin = kInf; }},
    {"splint.k_rot", [](SceneSpec& s) { s.splint.k_rot = kNan; }},
    {"splint.d_rot", [](SceneSpec& s) { s.splint.d_rot = 11.0; }},
    {"robot", [](SceneSpec& s) {
       s.robot = RobotKind::kNone;
       s.with_arm = false;
     }},
};

INSTANTIATE_TEST_SUITE_P(Fields, ValidateRejects, ::testing::ValuesIn(kBadFields),
                         [](const ::testing::TestParamInfo<BadField>& info) {
                           std::string n = info.param.name + "_" + std::to_string(info.index);
                           for (char& c : n) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return n;
                         });

TEST(Validate, AcceptsTheDefaultScenes) {
  for (const RobotKind r : {RobotKind::kAble, RobotKind::kEmu}) {
    EXPECT_NO_THROW(validate(default_scene(r, true)));
    EXPECT_NO_THROW(validate(default_scene(r, false)));
  }
  EXPECT_NO_THROW(validate(default_scene(RobotKind::kNone, true)));
}

TEST(MakeScene, SizesTheAbleToTheSubject) {
  const Anthropometrics a = anthropometrics(60, 1.60);
  const SceneSpec s = make_scene(RobotKind::kAble, true, a);
  EXPECT_DOUBLE_EQ(s.able_l_ua, 0.186 * 1.60);
  EXPECT_DOUBLE_EQ(s.able_l_fa, 0.146 * 1.60);
  EXPECT_DOUBLE_EQ(s.arm.body_mass, 60.0);
}

TEST(RobotKindNames, RoundTripAndRejectUnknown) {
  for (const RobotKind r : {RobotKind::kAble, RobotKind::kEmu, RobotKind::kNone}) {
    EXPECT_EQ(robot_kind_from_string(to_string(r)), r);
  }
  EXPECT_THROW(robot_kind_from_string("ABLE"), std::invalid_argument);
  EXPECT_THROW(robot_kind_from_string(""), std::invalid_argument);
}

struct SceneCase {
  const char* label;
  RobotKind robot;
  bool with_arm;
  const char* file;
  int nq, nu;
};

class EveryScene : public ::testing::TestWithParam<SceneCase> {};

TEST_P(EveryScene, CompilesWithTheExpectedCoordinatesAndActuators) {
  const SceneCase& c = GetParam();
  SceneSpec spec = default_scene(c.robot, c.with_arm);
  spec.timestep = 2e-4;
  EXPECT_EQ(scene_file(spec), c.file);
  const MjModelPtr m = compile_scene(spec);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->nq, c.nq);
  EXPECT_EQ(m->nv, c.nq);  // hinges only
  EXPECT_EQ(m->nu, c.nu);
  EXPECT_DOUBLE_EQ(m->opt.timestep, 2e-4);
  EXPECT_NEAR(m->opt.gravity[2], -9.81, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, EveryScene,
    ::testing::Values(SceneCase{"able", RobotKind::kAble, false, "scene_able.xml", 4, 4},
                      SceneCase{"emu", RobotKind::kEmu, false, "scene_emu.xml", 6, 3},
                      SceneCase{"arm", RobotKind::kNone, true, "scene_arm.xml", 4, 4},
                      SceneCase{"able_arm", RobotKind::kAble, true, "scene_able_arm.xml", 8, 8},
                      SceneCase{"emu_arm", RobotKind::kEmu, true, "scene_emu_arm.xml", 10, 7}),
    [](const ::testing::TestParamInfo<SceneCase>& info) { return std::string(info.param.label); });

TEST(CompileRobotOnly, KeepsOnlyTheRobot) {
  const SceneSpec spec = default_scene(RobotKind::kEmu, true);
  const MjModelPtr emu = compile_robot_only(RobotKind::kEmu, spec);
  EXPECT_EQ(emu->nq, 6);
  EXPECT_LT(mj_name2id(emu.get(), mjOBJ_JOINT, "arm_elbow"), 0);
  const MjModelPtr arm = compile_robot_only(RobotKind::kNone, spec);
  EXPECT_EQ(arm->nq, 4);
  EXPECT_GE(mj_name2id(arm.get(), mjOBJ_JOINT, "arm_elbow"), 0);
}

// The subject's anthropometrics reach the compiled arm.
TEST(CompileScene, ArmBodiesCarryTheSubjectsSegmentMasses) {
  const SceneSpec spec = make_scene(RobotKind::kNone, true, anthropometrics(90, 1.85));
  const MjModelPtr m = compile_scene(spec);
  const int ua = mj_name2id(m.get(), mjOBJ_BODY, "arm_upper");
  const int fa = mj_name2id(m.get(), mjOBJ_BODY, "arm_fore");
  const int hand = mj_name2id(m.get(), mjOBJ_BODY, "arm_hand");
  ASSERT_GE(ua, 0);
  ASSERT_GE(fa, 0);
  ASSERT_GE(hand, 0);
  EXPECT_NEAR(m->body_mass[ua], 0.028 * 90, 1e-12);
  EXPECT_NEAR(m->body_mass[fa], 0.016 * 90, 1e-12);
  EXPECT_NEAR(m->body_mass[hand], 0.006 * 90, 1e-12);
  EXPECT_NEAR(m->body_pos[3 * fa + 2], -0.186 * 1.85, 1e-12);
}

}  // namespace
}  // namespace armrehab::model
