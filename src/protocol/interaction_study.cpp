#include "armrehab/protocol/interaction_study.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "armrehab/protocol/session.hpp"
#include "study_util.hpp"

namespace armrehab::protocol {
namespace {

using detail::fmt;

const std::vector<std::string> kConditions = {"emu_transparent", "emu_joint_impedance",
                                              "able_transparent", "able_joint_impedance"};

std::string robot_of(const std::string& condition) { return condition.substr(0, condition.find('_')); }
std::string controller_of(const std::string& condition) {
  return condition.substr(condition.find('_') + 1);
}

}  // namespace

InteractionStudy load_interaction_study(const std::string& path, int subjects_override) {
  const ConfigNode root = ConfigNode::load_study(path, "interaction_check.yaml");
  root.only({"study", "description", "seed", "subjects", "conditions", "trials", "trial_duration"});
  InteractionStudy s;
  s.name = root.text("study");
  s.description = root.text("description");
  s.seed = static_cast<std::uint64_t>(root.integer("seed", 0, 1 << 30));
  s.subjects = read_subjects(root.child("subjects"), subjects_override);
  s.conditions = root.choices("conditions", kConditions);
  s.trials = root.integer("trials", 1, 100);
  s.trial_duration = root.number("trial_duration", 0.5, 60.0);
  s.config_yaml = root.dump();
  return s;
}

std::vector<Job> interaction_jobs(const InteractionStudy& s) {
  return subject_condition_jobs(s.seed, subject_names(s.subjects), s.conditions, s.trials,
                                [](const std::string& c) { return std::make_pair(robot_of(c), controller_of(c)); });
}

JobFunction interaction_job(const InteractionStudy& study) {
  return [study](const Job& job, JobContext& ctx) {
    const SubjectSpec& subject = study.subjects.at(job.subject);
    for (int k = 1; k <= job.trials; ++k) {
      if (ctx.stop_requested()) return;
      if (ctx.is_completed(k)) continue;
      SessionConfig c;
      c.robot = model::robot_kind_from_string(job.robot);
      c.controller = job.controller;
      c.duration = study.trial_duration;
      c.body_mass = subject.body_mass;
      c.height = subject.height;
      c.seed = job_seed(job.seed, k);
      c.keep_log = true;
      apply(study.hardware, c);
      const SessionResult r = run_session(c);

      TrialOutput out;
      out.index = k;
      out.phase = "hold_and_swing";
      // Session time from the nominal durations, so that a resumed run stores the same times.
      out.t_start = (k - 1) * study.trial_duration;
      out.t_end = out.t_start + r.sim_time;
      // Metrics: interaction forces, torque use, motion, safety.
      double torque_use = 0;
      for (int i = 0; i < r.peak_torque.size(); ++i) {
        torque_use = std::max(torque_use, r.peak_torque[i] / r.torque_limit[i]);
      }
      long trips = 0;
      for (const auto& e : r.events) trips += e.cause != safety::Cause::kEnableRequest;
      out.metrics["peak_cuff_force"] = r.peak_cuff_force;
      out.metrics["rms_cuff_force"] = rms_cuff_force(r);
      out.metrics["peak_torque_fraction"] = torque_use;
      out.metrics["wrist_travel"] = r.wrist_travel;
      out.metrics["safety_trips"] = static_cast<double>(trips);
      out.metrics["enabled_at_end"] = r.final_state == safety::SafetyState::kEnabled ? 1.0 : 0.0;
      // Signals at the outer rate.
      const int n = r.peak_torque.size();
      for (int i = 0; i < n; ++i) {
        SignalData q{"q" + std::to_string(i), "rad", 1000.0, {}}, tau{"tau" + std::to_string(i), "N m", 1000.0, {}};
        for (const auto& rec : r.log) {
          q.samples.push_back(rec.q[i]);
          tau.samples.push_back(rec.tau[i]);
        }
        out.signals.push_back(std::move(q));
        out.signals.push_back(std::move(tau));
      }
      SignalData f{"cuff_force", "N", 1000.0, {}};
      for (const auto& rec : r.log) f.samples.push_back(rec.cuff_force);
      out.signals.push_back(std::move(f));
      out.events = r.events;
      ctx.commit(out);
    }
  };
}

std::map<std::string, std::string> interaction_metric_units() {
  return {{"peak_cuff_force", "N"},  {"rms_cuff_force", "N"}, {"peak_torque_fraction", "1"},
          {"wrist_travel", "m"},     {"safety_trips", "count"}, {"enabled_at_end", "1 = yes"}};
}

std::vector<ClaimCheck> interaction_claims(const MetricsByCondition& m) {
  std::vector<ClaimCheck> out;
  auto values = [&](const std::string& cond, const std::string& metric) {
    std::vector<double> v;
    const auto it = m.find(cond);
    if (it == m.end()) return v;
    for (const auto& trial : it->second) {
      if (const auto f = trial.find(metric); f != trial.end()) v.push_back(f->second);
    }
    return v;
  };
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? NAN : s / v.size();
  };
  // EMU more transparent than the exoskeleton (seed 004, section III): smaller interaction force.
  const auto emu = values("emu_transparent", "rms_cuff_force");
  const auto able = values("able_transparent", "rms_cuff_force");
  if (!emu.empty() && !able.empty()) {
    ClaimCheck c;
    c.id = "interaction.1";
    c.statement = "In transparent mode the EMU loads the arm less than the exoskeleton (RMS interaction force)";
    c.source = "seed 004, section III (EMU against ArmeoPower)";
    c.value = fmt("EMU %.2f N", mean(emu)) + fmt(" vs ABLE %.2f N", mean(able));
    c.holds = mean(emu) < mean(able);
    out.push_back(c);
  }
  // Nominal sessions never trip the supervisor, and torque stays within the limits.
  double trips = 0, use = 0, enabled = 1;
  size_t n = 0;
  for (const auto& [cond, trials] : m) {
    for (const auto& t : trials) {
      trips += t.count("safety_trips") ? t.at("safety_trips") : 0;
      use = std::max(use, t.count("peak_torque_fraction") ? t.at("peak_torque_fraction") : 0);
      enabled = std::min(enabled, t.count("enabled_at_end") ? t.at("enabled_at_end") : 0);
      ++n;
    }
  }
  if (n > 0) {
    out.push_back({"interaction.2", "No nominal trial trips the safety supervisor",
                   "docs/safety.md", fmt("%.0f trips", trips), trips == 0 && enabled == 1});
    out.push_back({"interaction.3", "The written torque stays within the actuator limits",
                   "seed 000 (18/18/13/13 N m), seed 004 (48.5 N m)",
                   fmt("largest peak/limit %.3f", use), use <= 1.0});
  }
  return out;
}

}  // namespace armrehab::protocol
