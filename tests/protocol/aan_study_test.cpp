// The AAN study (seed 000): its task, beta calibration and a short protocol end to end through the
// study store.
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include <gtest/gtest.h>

#include "armrehab/model/chain_ik.hpp"
#include "armrehab/protocol/aan_study.hpp"
#include "armrehab/store/study_sink.hpp"

namespace armrehab::protocol {
namespace {

// The built-in configuration, shortened to 8 trials with every phase present, the comparator on
// the first subject only.
std::string short_config() {
  const AanStudy full = load_aan_study("");
  (void)full;
  std::string text;
  for (const auto& f : model::embedded_studies()) {
    if (std::string(f.name) == "aan_comparison.yaml") text = f.content;
  }
  auto replace = [&](const std::string& a, const std::string& b) {
    const size_t at = text.find(a);
    EXPECT_NE(at, std::string::npos) << a;
    text.replace(at, a.size(), b);
  };
  replace("trials: 40", "trials: 8");
  replace("fixed_pd: {kp: 200, subjects: 5}", "fixed_pd: {kp: 200, subjects: 1}");
  replace("relaxed: [26, 30], zero_gains_after: 35, new_coordination: [36, 40]",
          "relaxed: [3, 4], zero_gains_after: 6, new_coordination: [7, 8]");
  const std::string path = ::testing::TempDir() + "/aan_short.yaml";
  std::ofstream(path) << text;
  return path;
}

// The rod tip of posture q, with the subject's GH centre where the study's shoulder puts it.
Vec3 study_tip(const AanStudy& s, const model::ChainGeometry& g, const model::Vec4& q) {
  const Vec3 gh = s.shoulder == model::ShoulderModel::kRhythm
                      ? model::gh_offset(model::make_shoulder_rhythm(s.rhythm), q)
                      : Vec3::Zero();
  return gh + model::chain_tip(g, q);
}

void expect_corners_on_the_block(const AanStudy& s) {
  for (const SubjectSpec& subject : s.subjects) {
    const auto corners = aan_corners(s, subject, s.task.swivel);
    ASSERT_EQ(corners.size(), 4u);
    const model::Anthropometrics a = model::anthropometrics(subject.body_mass, subject.height);
    model::ChainGeometry g;
    g.l_ua = a.upper_arm.length;
    g.t_f = Vec3(0, 0, -a.forearm.length) + model::make_scene(model::RobotKind::kAble, true, a).rod_tip;
    double perimeter = 0;
    const auto alt = aan_corners(s, subject, s.task.swivel + s.task.new_swivel);
    for (int k = 0; k < 4; ++k) {
      const model::Vec4 q(corners[k][0], corners[k][1], corners[k][2], corners[k][3]);
      const model::Vec4 q2(corners[(k + 1) % 4][0], corners[(k + 1) % 4][1], corners[(k + 1) % 4][2],
                           corners[(k + 1) % 4][3]);
      const Vec3 p = study_tip(s, g, q);
      EXPECT_NEAR(p.x(), s.task.block_center.x(), 1e-9);
      EXPECT_NEAR(std::abs(p.y() - s.task.block_center.y()), 0.125, 1e-9);
      EXPECT_NEAR(std::abs(p.z() - s.task.block_center.z()), 0.125, 1e-9);
      perimeter += (study_tip(s, g, q2) - p).norm();
      // The new coordination keeps the tip on the corner with more abduction and internal rotation.
      const model::Vec4 qa(alt[k][0], alt[k][1], alt[k][2], alt[k][3]);
      EXPECT_NEAR((study_tip(s, g, qa) - p).norm(), 0, 1e-9) << "corner " << k;
      EXPECT_GT(alt[k][0], corners[k][0]) << "abduction, corner " << k;
      EXPECT_GT(alt[k][2], corners[k][2]) << "internal rotation, corner " << k;
    }
    EXPECT_NEAR(perimeter, 4 * 0.25, 1e-9);
  }
}

TEST(AanTask, CornersPutTheRodTipOnTheBlockCornersWithTheGhCentreOnTheRhythm) {
  const AanStudy s = load_aan_study("", 2);
  ASSERT_EQ(s.shoulder, model::ShoulderModel::kRhythm);
  EXPECT_EQ(s.misalignment.norm(), 0.0);
  expect_corners_on_the_block(s);
}

TEST(AanTask, CornersPutTheRodTipOnTheBlockCornersWithAFixedShoulder) {
  AanStudy s = load_aan_study("", 2);
  s.shoulder = model::ShoulderModel::kFixed;
  expect_corners_on_the_block(s);
}

TEST(AanTask, TheNewCoordinationChangesTheElbowOnlyWithTheGirdle) {
  AanStudy s = load_aan_study("", 1);
  const SubjectSpec& subject = s.subjects[0];
  const auto ref = aan_corners(s, subject, s.task.swivel);
  const auto alt = aan_corners(s, subject, s.task.swivel + s.task.new_swivel);
  double change = 0;
  for (int k = 0; k < 4; ++k) change = std::max(change, std::abs(alt[k][3] - ref[k][3]));
  EXPECT_GT(change, deg2rad(0.5));  // the moved GH centre changes the shoulder-to-tip distance
  s.shoulder = model::ShoulderModel::kFixed;
  const auto ref_f = aan_corners(s, subject, s.task.swivel);
  const auto alt_f = aan_corners(s, subject, s.task.swivel + s.task.new_swivel);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(alt_f[k][3], ref_f[k][3], 1e-9) << "corner " << k;
}

TEST(AanTask, MisalignmentComesFromTheGirdleOrFromTheConfiguredOffset) {
  AanStudy s = load_aan_study("", 2);
  const ShoulderMisalignment m = aan_misalignment(s);
  EXPECT_GT(m.postures, 0);
  EXPECT_GT(m.mean, 0.005);
  EXPECT_LE(m.mean, m.max);
  EXPECT_LT(m.max, 0.08);
  s.shoulder = model::ShoulderModel::kFixed;
  s.misalignment = Vec3(0, 0, 0.02);
  const ShoulderMisalignment f = aan_misalignment(s);
  EXPECT_NEAR(f.mean, 0.02, 1e-12);
  EXPECT_NEAR(f.max, 0.02, 1e-12);
}

TEST(AanBeta, CalibrationSeparatesRigidFromTransparentAndFollowsTheRule) {
  const AanStudy s = load_aan_study("", 1);
  const BetaCalibration c = calibrate_beta(s, s.subjects[0], 5);
  EXPECT_LT(c.z_rigid_ee * 20, c.z_transparent_ee);
  EXPECT_LT(c.z_rigid_alpha * 5, c.z_transparent_alpha);
  for (int i = 0; i < 4; ++i) EXPECT_LT(c.z_rigid_joint[i] * 5, c.z_transparent_joint[i]) << i;
  // beta = 2 gamma / z_transparent, per signal.
  const VecN eeb = beta_for(s, control::AanStrategy::kEeb, c);
  const VecN jbj = beta_for(s, control::AanStrategy::kJbj, c);
  const VecN sjb = beta_for(s, control::AanStrategy::kSjb, c);
  for (int i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(eeb[i], 2 * 8.0 / c.z_transparent_ee);
    EXPECT_DOUBLE_EQ(jbj[i], 2 * 8.0 / c.z_transparent_joint[i]);
    EXPECT_DOUBLE_EQ(sjb[i], 2 * 8.0 / c.z_transparent_alpha);
  }
  // So an uncorrected passive error gives the largest increase: beta z_T - gamma = gamma.
  EXPECT_NEAR(eeb[0] * c.z_transparent_ee - 8.0, 8.0, 1e-9);
  // The paper's preset.
  EXPECT_EQ(paper_beta(control::AanStrategy::kJbj)[0], 0.1);
  EXPECT_EQ(paper_beta(control::AanStrategy::kJbj)[3], 0.05);
  EXPECT_EQ(paper_beta(control::AanStrategy::kSjb)[2], 0.01);
}

TEST(AanStudy, ShortProtocolEndToEndThroughTheStore) {
  const AanStudy s = load_aan_study(short_config(), 2);
  const std::string db = ::testing::TempDir() + "/aan_short.db";
  std::filesystem::remove(db);
  std::filesystem::remove(db + "-wal");
  std::filesystem::remove(db + "-shm");
  store::StudyStore st(db);
  store::StudySink sink(st, {s.name, s.config_yaml, "test", s.subjects});
  RunnerOptions o;
  o.progress = false;
  o.workers = 2;
  const RunReport r = run_jobs(aan_jobs(s), aan_job(s), sink, o);
  ASSERT_TRUE(r.errors.empty()) << r.errors[0];
  EXPECT_EQ(r.trials_done, 2 * 3 * 8 + 8);  // FIXED_PD on one subject

  TrialMetrics m;
  for (const auto& session : st.sessions()) {
    auto& per = m[session.condition];
    per.resize(9);
    const auto trials = st.trials(session.id);
    ASSERT_EQ(trials.size(), 8u);
    for (const auto& t : trials) {
      per[t.index].push_back(t.metrics);
      EXPECT_EQ(t.phase, aan_phase(s, t.index));
      // The comparator's stiff PD snaps the arm from the new coordination's start toward the
      // reference and trips the velocity limit (docs/aan.md); no other trial trips.
      if (session.condition != kFixedPd || t.phase != "new_coordination") {
        EXPECT_EQ(t.metrics.at("safety_trips"), 0.0) << session.job_key << " trial " << t.index;
      }
    }
    // Trial 1 starts from the protocol's gains; the gains are zeroed after trial 6, except the
    // comparator's, which stay at Kp = 200 in every trial.
    EXPECT_EQ(trials[0].metrics.at("kp1"), 200.0);
    EXPECT_NEAR(trials[0].metrics.at("kd1"), 20.0 / 3.0, 1e-12);
    const bool fixed = session.condition == kFixedPd;
    for (int i = 1; i <= 4; ++i) {
      const std::string kp = "kp" + std::to_string(i);
      if (fixed) {
        for (const auto& t : trials) EXPECT_EQ(t.metrics.at(kp), 200.0);
      } else {
        EXPECT_EQ(trials[6].metrics.at(kp), 0.0);
      }
    }
    // The subject's adaptation (two_state by default) from trial to trial, by hand from the stored
    // scale and error: x_s(0) = 1, x_f(0) = 0, each process x <- A x + B e.
    std::array<double, 4> xf{0, 0, 0, 0}, xs{1, 1, 1, 1};
    for (const auto& t : trials) {
      for (int i = 0; i < 4; ++i) {
        const std::string j = std::to_string(i + 1);
        EXPECT_NEAR(t.metrics.at("ff_scale" + j), xf[i] + xs[i], 1e-12) << session.job_key << " trial " << t.index;
        const double e = t.metrics.at("ff_error" + j);
        xf[i] = s.adaptation.a_fast * xf[i] + s.adaptation.b_fast * e;
        xs[i] = s.adaptation.a_slow * xs[i] + s.adaptation.b_slow * e;
      }
      // The contribution is effort times a weighted mean of x: within x's range times effort.
      const double effort = t.phase == "relaxed" ? s.relaxed_effort : s.active.effort;
      double lo = 1e9, hi = -1e9;
      for (int i = 1; i <= 4; ++i) {
        lo = std::min(lo, t.metrics.at("ff_scale" + std::to_string(i)));
        hi = std::max(hi, t.metrics.at("ff_scale" + std::to_string(i)));
      }
      EXPECT_GE(t.metrics.at("contribution"), effort * lo - 1e-12);
      EXPECT_LE(t.metrics.at("contribution"), effort * hi + 1e-12);
    }
    // The stored state is the gains after the last trial, continued from trial to trial.
    const auto state = st.controller_state(session.subject_id, "able", session.condition);
    ASSERT_TRUE(state);
    EXPECT_EQ(state->trial_index, 8);
    // Global strategies adapt every joint alike.
    if (session.condition != "JBJ" && !fixed) {
      for (const auto& t : trials)
        for (int i = 2; i <= 4; ++i) EXPECT_EQ(t.metrics.at("kp" + std::to_string(i)), t.metrics.at("kp1"));
    }
  }
  // The adaptation law by hand between two stored trials of JBJ: Kp(2) = Kp(1) + min(beta z - gamma, gamma).
  for (const auto& session : st.sessions()) {
    if (session.condition != "JBJ") continue;
    const auto trials = st.trials(session.id);
    for (int i = 1; i <= 4; ++i) {
      const std::string j = std::to_string(i);
      const double dk = std::min(trials[0].metrics.at("beta" + j) * trials[0].metrics.at("z_joint" + j) - 8.0, 8.0);
      EXPECT_NEAR(trials[1].metrics.at("kp" + j), std::clamp(200.0 + dk, 0.0, 300.0), 1e-9);
    }
  }
  const auto claims = aan_claims(s, m);
  ASSERT_EQ(claims.size(), 8u);
  EXPECT_EQ(claims.back().id, "aan.8");
  // A rerun resumes: nothing to do, nothing duplicated.
  const RunReport again = run_jobs(aan_jobs(s), aan_job(s), sink, o);
  EXPECT_EQ(again.trials_done, 0);
  EXPECT_EQ(again.trials_skipped, 56);
}

// Synthetic metrics: per condition, per trial, one map per subject with its contribution.
TrialMetrics synthetic(const std::map<std::string, std::function<double(int subject, int k)>>& by, int subjects, int trials) {
  TrialMetrics m;
  for (const auto& [c, f] : by) {
    auto& per = m[c];
    per.resize(trials + 1);
    for (int k = 1; k <= trials; ++k)
      for (int j = 0; j < subjects; ++j) per[k].push_back({{"contribution", f(j, k)}});
  }
  return m;
}

TEST(AanSlacking, ContributionChangeIsTheWindowsEndMinusTheFirstTrialsPerSubject) {
  // Subject j: c(k) = 1 - a_j (k - 1), a_j = 0.002 (j + 1). Trials 1-5: 1 - 2 a_j; trials 31-35:
  // 1 - 32 a_j, so the change is -30 a_j: -0.06, -0.12, -0.18, mean -0.12, SD 0.06.
  const auto m = synthetic({{"FIXED_PD", [](int j, int k) { return 1 - 0.002 * (j + 1) * (k - 1); }}}, 3, 40);
  const ContributionChange c = contribution_change(m, "FIXED_PD", 35);
  EXPECT_EQ(c.subjects, 3);
  EXPECT_NEAR(c.first, 1 - 2 * 0.004, 1e-12);
  EXPECT_NEAR(c.last, 1 - 32 * 0.004, 1e-12);
  EXPECT_NEAR(c.change, -30 * 0.004, 1e-12);
  EXPECT_NEAR(c.se, 0.06 / std::sqrt(3.0), 1e-12);
  // Trials 38-40 against 1-3: 1 - 38 a_j against 1 - a_j.
  EXPECT_NEAR(contribution_change(m, "FIXED_PD", 40, 3).change, -37 * 0.004, 1e-12);
  EXPECT_EQ(contribution_change(m, "EEB", 35).subjects, 0);
  EXPECT_TRUE(std::isnan(contribution_change(m, "EEB", 35).change));
  // A window that does not fit gives no subject.
  EXPECT_EQ(contribution_change(m, "FIXED_PD", 8, 5).subjects, 0);
}

TEST(AanSlacking, WindowEndsBeforeTheGainReset) {
  AanStudy s = load_aan_study("");
  EXPECT_EQ(slacking_window_end(s), 35);
  s.zero_gains_after = 0;
  EXPECT_EQ(slacking_window_end(s), 40);
}

TEST(AanSlacking, ClaimHoldsOnlyWhenThePdFallsAndEveryAanStrategyFallsLess) {
  auto pd = [](int, int k) { return 1 - 0.004 * (k - 1); };            // change -0.12
  auto less = [](int, int k) { return 1 - 0.002 * (k - 1); };          // -0.06
  auto same = [](int, int k) { return 1 - 0.004 * (k - 1) + 0.001; };  // -0.12: not less
  auto flat = [](int, int) { return 0.9; };
  auto verdict = [](const TrialMetrics& m) {
    const auto c = slacking_claim(m, 35);
    EXPECT_TRUE(c.has_value());
    return c && c->holds;
  };
  EXPECT_TRUE(verdict(synthetic({{"FIXED_PD", pd}, {"EEB", less}, {"JBJ", less}, {"SJB", flat}}, 2, 40)));
  EXPECT_FALSE(verdict(synthetic({{"FIXED_PD", pd}, {"EEB", less}, {"JBJ", same}, {"SJB", less}}, 2, 40)));
  EXPECT_FALSE(verdict(synthetic({{"FIXED_PD", flat}, {"EEB", flat}, {"JBJ", flat}, {"SJB", flat}}, 2, 40)));
  // A fall within the 0.01 margin is not a fall: 0.0002 per trial, -0.006.
  EXPECT_FALSE(verdict(synthetic({{"FIXED_PD", [](int, int k) { return 1 - 0.0002 * (k - 1); }}, {"EEB", flat}}, 2, 40)));
  // Without the comparator or without an AAN strategy there is no claim.
  EXPECT_FALSE(slacking_claim(synthetic({{"EEB", less}}, 2, 40), 35).has_value());
  EXPECT_FALSE(slacking_claim(synthetic({{"FIXED_PD", pd}}, 2, 40), 35).has_value());
  // Its value names the window and every condition's numbers.
  const auto c = slacking_claim(synthetic({{"FIXED_PD", pd}, {"EEB", less}}, 2, 40), 35);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->id, "aan.8");
  EXPECT_NE(c->value.find("trials 1-5 -> 31-35"), std::string::npos) << c->value;
  EXPECT_NE(c->value.find("FIXED_PD 0.992 -> 0.872 (change -0.120"), std::string::npos) << c->value;
  EXPECT_NE(c->value.find("EEB 0.996 -> 0.936 (change -0.060"), std::string::npos) << c->value;
}

TEST(AanSlacking, AConfigurationWithoutAdaptationIsTheSubjectBeforeIt) {
  // A configuration written before the adaptation (and stored with its studies) loads as `none`.
  std::string text;
  for (const auto& f : model::embedded_studies()) {
    if (std::string(f.name) == "aan_comparison.yaml") text = f.content;
  }
  const std::string from = "  adaptation: two_state\n";
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.erase(at, from.size());
  const size_t rates = text.find("  adaptation_rates:");
  ASSERT_NE(rates, std::string::npos);
  text.erase(rates, text.find('\n', rates) + 1 - rates);
  const std::string path = ::testing::TempDir() + "/aan_before.yaml";
  std::ofstream(path) << text;
  EXPECT_EQ(load_aan_study(path).adaptation.model, human::AdaptationModel::kNone);
}

TEST(AanSlacking, ComparatorRunsOnTheConfiguredSubjectsWithFixedGains) {
  AanStudy s = load_aan_study("");
  EXPECT_EQ(s.strategies.back(), kFixedPd);
  EXPECT_EQ(s.fixed_pd_kp, 200.0);
  EXPECT_EQ(s.adaptation.model, human::AdaptationModel::kTwoState);
  s.fixed_pd_subjects = 2;
  int pd = 0, eeb = 0;
  for (const Job& j : aan_jobs(s)) {
    pd += j.condition == kFixedPd;
    eeb += j.condition == "EEB";
    if (j.condition == kFixedPd) {
      EXPECT_LT(j.subject, 2);
    }
  }
  EXPECT_EQ(pd, 2);
  EXPECT_EQ(eeb, static_cast<int>(s.subjects.size()));
}

TEST(AanStudy, ConfigurationErrorsNameTheKey) {
  EXPECT_THROW(load_aan_study("", 0, {"EEB", "XYZ"}), std::invalid_argument);
  std::string text;
  for (const auto& f : model::embedded_studies()) {
    if (std::string(f.name) == "aan_comparison.yaml") text = f.content;
  }
  const std::string bad = ::testing::TempDir() + "/aan_bad.yaml";
  std::string t = text;
  t.replace(t.find("trial_duration: 10.0"), 20, "trial_duration: 4.0");
  std::ofstream(bad) << t;
  try {
    load_aan_study(bad);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("trial_duration"), std::string::npos) << e.what();
  }
  // An unknown shoulder model and a clavicle outside its range name their keys.
  for (const auto& [from, to, key] : std::vector<std::array<std::string, 3>>{
           {"\n  shoulder: rhythm", "\n  shoulder: floating", "subject.shoulder"},
           {"clavicle_length: 0.15", "clavicle_length: 0.35", "clavicle_length"},
           {"adaptation: two_state", "adaptation: three_state", "subject.adaptation"},
           {"a_slow: 0.996", "a_slow: 1.2", "subject.adaptation_rates.a_slow"},
           {"b_fast: 0.03", "b_fast: -0.1", "subject.adaptation_rates.b_fast"},
           {"fixed_pd: {kp: 200", "fixed_pd: {kp: 500", "fixed_pd.kp"},
           {"fixed_pd: {kp: 200, subjects: 5}", "fixed_pd: {kp: 200, subjects: 0}", "fixed_pd.subjects"},
           {"strategies: [EEB, JBJ, SJB, FIXED_PD]", "strategies: [EEB, PD]", "strategies"}}) {
    std::string u = text;
    u.replace(u.find(from), from.size(), to);
    std::ofstream(bad) << u;
    try {
      load_aan_study(bad);
      FAIL() << key;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace armrehab::protocol
