#include "armrehab/protocol/arm_support_study.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "armrehab/analysis/descriptive.hpp"
#include "armrehab/control/arm_support.hpp"
#include "armrehab/human/posture_subject.hpp"
#include "armrehab/model/chain_ik.hpp"
#include "armrehab/model/emu_kinematics.hpp"
#include "armrehab/protocol/config.hpp"
#include "armrehab/protocol/session.hpp"
#include "study_util.hpp"
#include "armrehab/rt/planner.hpp"

namespace armrehab::protocol {
namespace {

using detail::fmt;
using detail::wrist_chain;

// Postures whose shoulder torque has more than this fraction along SW are out of the method's
// reach (10 %: the force can give at least 99.5 % of |tau_sg|).
constexpr double kMaxAxial = 0.1;

std::string percent(double level) { return std::to_string(static_cast<int>(std::lround(100 * level))); }

// The subject's torque, averaged over the end of the hold: a driver around the real subject.
class TorqueRecorder final : public sim::ArmDriver {
 public:
  TorqueRecorder(std::unique_ptr<sim::ArmDriver> inner, double from) : inner_(std::move(inner)), from_(from) {}
  sim::Vec4 torque(const sim::PlantOutput& out) override {
    const sim::Vec4 tau = inner_->torque(out);
    if (out.t >= from_) {
      sum_ += tau;
      ++n_;
    }
    return tau;
  }
  sim::Vec4 mean() const { return n_ ? sim::Vec4(sum_ / static_cast<double>(n_)) : sim::Vec4::Zero(); }

 private:
  std::unique_ptr<sim::ArmDriver> inner_;
  double from_;
  sim::Vec4 sum_ = sim::Vec4::Zero();
  long n_ = 0;
};

}  // namespace

std::string hold_condition(double level) { return "hold_" + percent(level); }
std::string reach_condition(double level) { return "reach_" + percent(level); }

ArmSupportStudy load_arm_support_study(const std::string& path, int subjects_override) {
  const ConfigNode root = ConfigNode::load_study(path, "arm_support.yaml");
  root.only({"study", "description", "seed", "subjects", "subject", "hold", "reach", "sensitivity"});
  ArmSupportStudy s;
  s.name = root.text("study");
  s.description = root.text("description");
  s.seed = static_cast<std::uint64_t>(root.integer("seed", 0, 1 << 30));
  s.subjects = read_subjects(root.child("subjects"), subjects_override);
  // The reaches are the transparency study's (targets, start, timing, tracker), with this file's
  // subject: the physiological reaching subject of docs/subjects.md (issue 12), whose shoulder
  // is also the holds'.
  s.reach = load_transparency_study("", 0, 1);
  s.reach.adaptation = detail::read_reaching_subject(root.child("subject"), s.reach.subject, s.shoulder);
  auto levels = [&](const ConfigNode& n) {
    const size_t count = n.child("levels").items().size();
    if (count < 1 || count > 5) throw std::invalid_argument(n.file() + ": " + n.path() + ".levels: 1 to 5 levels");
    return n.numbers("levels", count, 0.0, 1.0);
  };
  const ConfigNode h = root.child("hold");
  h.only({"levels", "abduction_deg", "flexion_deg", "rotation_deg", "elbow_deg", "hold_time", "measure_window",
          "stiffness", "damping"});
  s.hold_levels = levels(h);
  auto list = [&](const std::string& key) {
    const size_t count = h.child(key).items().size();
    if (count < 1 || count > 10) throw std::invalid_argument(h.file() + ": hold." + key + ": 1 to 10 angles");
    return h.numbers(key, count, -90, 150);
  };
  const auto abd = list("abduction_deg"), flex = list("flexion_deg"), elbow = list("elbow_deg");
  const double rot = h.number("rotation_deg", -60, 60);
  for (double a : abd)
    for (double f : flex)
      for (double e : elbow) s.postures.push_back(sim::Vec4(deg2rad(a), deg2rad(f), deg2rad(rot), deg2rad(e)));
  s.hold_time = h.number("hold_time", 1.0, 20.0);
  s.measure_window = h.number("measure_window", 0.1, s.hold_time / 2);
  s.hold_stiffness = h.number("stiffness", 10, 1000);
  s.hold_damping = h.number("damping", 0.5, 100);

  const ConfigNode r = root.child("reach");
  r.only({"levels", "repetitions", "gravity_fraction"});
  s.reach_levels = levels(r);
  s.reach_repetitions = r.integer("repetitions", 1, 20);
  s.gravity_fraction = r.number("gravity_fraction", 0, 1);
  s.reach.repetitions = s.reach_repetitions;
  s.reach.subjects = s.subjects;
  s.reach.shoulder = s.shoulder;
  if (root.has("sensitivity")) s.sensitivity = read_sensitivity(root.child("sensitivity"));
  s.config_yaml = root.dump();
  // Every posture within the EMU's reach for every subject.
  const Vec3 base = model::SceneSpec{}.emu_base;
  for (const SubjectSpec& subject : s.subjects) {
    const model::ChainGeometry g = wrist_chain(subject);
    for (size_t k = 0; k < s.postures.size(); ++k) {
      if (!model::emu::inverse(arm_tip(s.shoulder, g, s.postures[k]) - base)) {
        char buf[160];
        std::snprintf(buf, sizeof(buf), "%s: hold posture %zu (abduction %.0f, flexion %.0f, elbow %.0f deg) is out of the EMU's reach for %s",
                      root.file().c_str(), k + 1, s.postures[k][0] * 180 / kPi, s.postures[k][1] * 180 / kPi,
                      s.postures[k][3] * 180 / kPi, subject.name.c_str());
        throw std::invalid_argument(buf);
      }
    }
  }
  return s;
}

std::vector<Job> arm_support_jobs(const ArmSupportStudy& s) {
  std::vector<std::string> conditions;
  for (double l : s.hold_levels) conditions.push_back(hold_condition(l));
  for (double l : s.reach_levels) conditions.push_back(reach_condition(l));
  std::vector<Job> jobs = subject_condition_jobs(s.seed, subject_names(s.subjects), conditions, 1, [](const std::string&) {
    return std::make_pair(std::string("emu"), std::string("arm_support"));
  });
  for (Job& j : jobs) {
    j.trials = j.condition.rfind("hold_", 0) == 0 ? static_cast<int>(s.postures.size())
                                                   : s.reach_repetitions * static_cast<int>(s.reach.targets.size());
  }
  return jobs;
}

JobFunction arm_support_job(const ArmSupportStudy& s) {
  ArmSupportStudy study = s;
  study.reach.hardware = s.hardware;  // the reaches run on the study's hardware too
  return [study](const Job& job, JobContext& ctx) {
    const SubjectSpec& subject = study.subjects.at(job.subject);
    const bool hold = job.condition.rfind("hold_", 0) == 0;
    const double level = std::stod(job.condition.substr(job.condition.find('_') + 1)) / 100.0;
    const model::Anthropometrics body = model::anthropometrics(subject.body_mass, subject.height);
    double t_total = 0;
    for (int k = 1; k <= job.trials; ++k) {
      if (ctx.stop_requested()) return;
      if (ctx.is_completed(k)) continue;
      TrialOutput out;
      if (hold) {
        const sim::Vec4 q0 = study.postures[k - 1];
        SessionConfig c;
        c.robot = model::RobotKind::kEmu;
        c.controller = "arm_support";
        c.support_level = level;
        c.duration = study.hold_time;
        c.body_mass = subject.body_mass;
        c.height = subject.height;
        c.seed = job_seed(job.seed, k);
        apply(study.hardware, c);
        SessionParts parts;
        parts.start_posture = q0;
        const ShoulderSpec shoulder = study.shoulder;
        parts.scene = [shoulder](model::SceneSpec& scene) {
          scene.strap_at_reset = true;
          apply_shoulder(shoulder, scene);
        };
        TorqueRecorder* recorder = nullptr;
        const double from = study.hold_time - study.measure_window;
        human::PostureSubjectParams hp;
        hp.effort = 1.0;  // the subject carries their own arm, as they know it
        hp.stiffness = study.hold_stiffness;
        hp.damping = study.hold_damping;
        hp.amplitude = 0;
        parts.subject = [&recorder, q0, hp, from](const model::RobotModel& arm) {
          auto r = std::make_unique<TorqueRecorder>(std::make_unique<human::PostureSubject>(arm, q0, hp), from);
          recorder = r.get();
          return r;
        };
        parts.planner = [] { return std::make_unique<rt::HoldPlanner>(0, 0.0, 0.0); };
        Session session(c, parts);
        const SessionResult r = session.run();
        const sim::Vec4 tau = recorder->mean();
        const auto* support = dynamic_cast<const control::ArmSupport*>(&session.controller());
        // The model's F_eq at the true posture (about the subject's GH centre, which the girdle
        // moves), for comparison with what the robot gave.
        const sim::PlantOutput& po = session.plant().output();
        const bool girdle = study.shoulder.model == model::ShoulderModel::kRhythm;
        const Vec3 S = girdle ? po.p_shoulder : Vec3::Zero();
        const Vec3 f_eq = control::equivalent_wrist_force(control::arm_weight_params(body), S, po.p_elbow, po.p_wrist);
        out.phase = "hold";
        out.metrics["posture"] = k;
        out.metrics["level"] = level;
        out.metrics["shoulder_torque"] = tau.head<3>().norm();
        out.metrics["elbow_torque"] = std::abs(tau[3]);
        out.metrics["support_force"] = support ? support->force().norm() : 0.0;
        out.metrics["f_eq"] = f_eq.norm();
        // The part of the shoulder torque along SW, which no force at the wrist can give.
        const Vec3 tau_sg = control::shoulder_gravity_torque(control::arm_weight_params(body), S, po.p_elbow, po.p_wrist);
        out.metrics["tau_sg"] = tau_sg.norm();
        const Vec3 sw = girdle ? Vec3(po.p_wrist - S) : po.p_wrist;
        out.metrics["axial_fraction"] = tau_sg.norm() > 0 ? std::abs(tau_sg.dot(sw.normalized())) / tau_sg.norm() : 0.0;
        if (girdle) {
          // How far the GH centre is from the law's calibrated one, and from the law's estimate.
          out.metrics["gh_displacement"] = po.p_shoulder.norm();
          out.metrics["shoulder_estimate_error"] = support ? (support->shoulder() - po.p_shoulder).norm() : NAN;
        }
        out.metrics["saturated"] = support && support->saturated() ? 1.0 : 0.0;
        out.metrics["wrist_x"] = po.p_wrist.x();
        out.metrics["wrist_z"] = po.p_wrist.z();
        long trips = 0;
        for (const auto& e : r.events) trips += e.cause != safety::Cause::kEnableRequest;
        out.metrics["safety_trips"] = static_cast<double>(trips);
        out.metrics["notices"] = static_cast<double>(r.notices.size());
        out.events = r.events;
        out.notices = r.notices;
        out.aborted = trips > 0;
        out.t_end = r.sim_time;
      } else {
        ReachTrialSpec spec;
        spec.robot = model::RobotKind::kEmu;
        spec.controller = "arm_support";
        spec.support_level = level;
        spec.gravity_fraction = study.gravity_fraction;
        spec.target = target_of(study.reach, k);
        out = run_reach_trial(study.reach, subject, spec, job_seed(job.seed, k));
        out.metrics["repetition"] = repetition_of(study.reach, k);
        out.metrics["level"] = level;
      }
      out.index = k;
      out.t_start = t_total;
      out.t_end += t_total;
      t_total = out.t_end;
      ctx.commit(out);
    }
  };
}

std::map<std::string, std::string> arm_support_metric_units() {
  std::map<std::string, std::string> u = transparency_metric_units();
  u.insert({{"posture", "index"},        {"level", "1"},          {"shoulder_torque", "N m"},
            {"elbow_torque", "N m"},     {"support_force", "N"},  {"f_eq", "N"},
            {"saturated", "1 = yes"},    {"wrist_x", "m"},        {"wrist_z", "m"},
            {"safety_trips", "count"},   {"notices", "count"},    {"tau_sg", "N m"},
            {"axial_fraction", "1"},     {"gh_displacement", "m"},  {"shoulder_estimate_error", "m"}});
  return u;
}

std::vector<ClaimCheck> arm_support_claims(const ArmSupportStudy& s, const SupportMetrics& m) {
  std::vector<ClaimCheck> out;
  const std::string off = hold_condition(0.0), full = hold_condition(1.0), half = hold_condition(0.5);
  if (!m.count(off)) return out;
  // Per subject and posture: the reduction of the shoulder torque at a level against none.
  auto reductions = [&](const std::string& cond, bool unsaturated_only, int& skipped, const char* metric) {
    std::vector<double> v;
    skipped = 0;
    if (!m.count(cond)) return v;
    for (const auto& [subject, trials] : m.at(cond)) {
      const auto it = m.at(off).find(subject);
      if (it == m.at(off).end()) continue;
      for (size_t k = 0; k < trials.size() && k < it->second.size(); ++k) {
        // Where the robot can give the force: not saturated, and the shoulder torque (nearly)
        // normal to SW, so that a force at the wrist can produce it (docs/arm_support.md).
        if (unsaturated_only && (trials[k].at("saturated") > 0 || trials[k].at("axial_fraction") > kMaxAxial)) {
          ++skipped;
          continue;
        }
        const double t0 = it->second[k].at(metric);
        if (t0 > 1e-6) v.push_back(1.0 - trials[k].at(metric) / t0);
      }
    }
    return v;
  };
  const char* src = "seed 004, section IV; issue: validation in simulation";
  int skipped = 0;
  const auto r100 = reductions(full, true, skipped, "shoulder_torque");
  if (!r100.empty()) {
    const double lo = *std::min_element(r100.begin(), r100.end());
    out.push_back({"arm_support.1",
                   "At 100 % support the shoulder torque the subject produces falls by at least 90 % wherever the "
                   "robot can give the force",
                   src,
                   fmt("median %.1f %%", 100 * analysis::quantile(r100, 0.5)) + fmt(", least %.1f %%", 100 * lo) +
                       " over " + std::to_string(r100.size()) + " postures (" + std::to_string(skipped) +
                       " saturated or out of the shoulder's plane left out)",
                   lo >= 0.9});
  }
  int skipped_half = 0;
  const auto r50 = reductions(half, true, skipped_half, "shoulder_torque");
  if (!r50.empty()) {
    const double med = analysis::quantile(r50, 0.5);
    out.push_back({"arm_support.2", "The support scales with its level: 50 % support halves the shoulder torque",
                   "the law F = s F_eq", fmt("median reduction %.1f %%", 100 * med), std::abs(med - 0.5) <= 0.1});
  }
  // Out of that plane: the reduction is bounded by the axial part.
  {
    std::vector<double> v;
    if (m.count(full) && m.count(off)) {
      for (const auto& [subject, trials] : m.at(full)) {
        const auto& zero = m.at(off).at(subject);
        for (size_t k = 0; k < trials.size() && k < zero.size(); ++k) {
          if (trials[k].at("axial_fraction") > kMaxAxial && trials[k].at("saturated") == 0) {
            v.push_back(1.0 - trials[k].at("shoulder_torque") / zero[k].at("shoulder_torque"));
          }
        }
      }
    }
    if (!v.empty()) {
      out.push_back({"arm_support.5",
                     "Out of the vertical plane through the shoulder and wrist, the part of the shoulder torque along "
                     "SW is left to the subject (no wrist force has a moment along SW)",
                     "eq. 3; docs/arm_support.md",
                     fmt("reduction %.0f", 100 * *std::min_element(v.begin(), v.end())) +
                         fmt("-%.0f %%", 100 * *std::max_element(v.begin(), v.end())) + " at " +
                         std::to_string(v.size()) + " such postures",
                     *std::max_element(v.begin(), v.end()) < 0.95});
    }
  }
  int unused = 0;
  const auto e100 = reductions(full, true, unused, "elbow_torque");
  if (!e100.empty()) {
    const double med = analysis::quantile(e100, 0.5);
    out.push_back({"arm_support.3",
                   "The method does not cancel the elbow torque (it minimises the shoulder's only)",
                   "seed 004, section IV-A; docs/arm_support.md",
                   fmt("median elbow-torque change at 100 %%: %+.0f %%", -100 * med), med < 0.9});
  }
  // Reaching: the weak subject is more accurate with the support on.
  if (s.reach_levels.size() >= 2) {
    const double lo = *std::min_element(s.reach_levels.begin(), s.reach_levels.end());
    const double hi = *std::max_element(s.reach_levels.begin(), s.reach_levels.end());
    auto median_of = [&](const std::string& cond, const char* metric) {
      std::vector<double> v;
      if (m.count(cond))
        for (const auto& [subject, trials] : m.at(cond))
          for (const auto& t : trials)
            if (t.count(metric)) v.push_back(t.at(metric));
      return v.empty() ? NAN : analysis::quantile(v, 0.5);
    };
    const double a0 = median_of(reach_condition(lo), "accuracy"), a1 = median_of(reach_condition(hi), "accuracy");
    if (std::isfinite(a0) && std::isfinite(a1)) {
      out.push_back({"arm_support.4",
                     "A weak subject (carrying " + percent(s.gravity_fraction) +
                         " % of their arm) reaches more accurately with the support on",
                     "seed 004, section IV (de-weighting)",
                     fmt("accuracy %.1f mm", 1000 * a0) + " at " + percent(lo) + fmt(" %%, %.1f mm", 1000 * a1) +
                         " at " + percent(hi) + " %",
                     a1 < a0});
    }
  }
  return out;
}

ShoulderMisalignment arm_support_misalignment(const ArmSupportStudy& s) {
  ShoulderMisalignment out;
  // The GH offset depends on the posture only: the same for every subject.
  for (const sim::Vec4& q : s.postures) out.add(gh_centre(s.shoulder, q).norm());
  out.finish();
  return out;
}

std::vector<ClaimCheck> arm_support_claims_in_memory(const ArmSupportStudy& s, int workers) {
  MemorySink sink;
  run_in_memory(arm_support_jobs(s), arm_support_job(s), workers, "arm-support", sink);
  // The metrics as `armrehab study arm-support` reads them from a store: completed trials in
  // index order, per condition and subject.
  std::map<std::string, std::map<std::string, std::map<int, std::map<std::string, double>>>> by_index;
  for (const auto& [job, trial] : sink.trials()) {
    if (!trial.aborted) by_index[job.condition][s.subjects.at(job.subject).name][trial.index] = trial.metrics;
  }
  SupportMetrics m;
  for (const auto& [condition, subjects] : by_index) {
    for (const auto& [subject, trials] : subjects) {
      for (const auto& [index, metrics] : trials) m[condition][subject].push_back(metrics);
    }
  }
  return arm_support_claims(s, m);
}

}  // namespace armrehab::protocol
