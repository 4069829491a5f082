#include "armrehab/protocol/transparency_study.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "armrehab/analysis/descriptive.hpp"
#include "armrehab/analysis/metrics.hpp"
#include "armrehab/model/anthropometrics.hpp"
#include "armrehab/model/chain_ik.hpp"
#include "armrehab/protocol/config.hpp"
#include "armrehab/protocol/session.hpp"
#include "study_util.hpp"
#include "armrehab/rt/planner.hpp"

namespace armrehab::protocol {
namespace {

using detail::vec3;
using detail::fmt;
using detail::wrist_chain;

const std::vector<std::string> kConditions = {"free", "emu", "exoskeleton"};

model::RobotKind robot_of(const std::string& condition) {
  if (condition == "emu") return model::RobotKind::kEmu;
  if (condition == "exoskeleton") return model::RobotKind::kAble;
  return model::RobotKind::kNone;
}

// The movement's metrics from the tracker's samples (t0 = 0 at the go).
std::map<std::string, double> reach_metrics(const TransparencyStudy& s, const analysis::Trajectory& traj,
                                            const Vec3& target) {
  std::map<std::string, double> m;
  const std::vector<double> v = analysis::speed(traj);
  m["peak_speed"] = analysis::peak_speed(traj);
  m["time_of_peak_speed"] = analysis::time_of_peak_speed(traj, s.start_fraction);
  m["sal"] = analysis::sal(v, traj.fs);
  m["sparc"] = analysis::sparc(v, traj.fs);
  m["curvature"] = analysis::curvature(traj, traj.p.front(), s.movement_time);
  m["accuracy"] = analysis::accuracy(traj, target, s.movement_time);
  return m;
}

}  // namespace

const std::vector<std::string>& transparency_metrics() {
  static const std::vector<std::string> m = {"peak_speed", "time_of_peak_speed", "sal",
                                             "curvature",  "accuracy",           "sparc"};
  return m;
}

TransparencyStudy load_transparency_study(const std::string& path, int subjects_override,
                                          int repetitions_override) {
  const ConfigNode root = ConfigNode::load_study(path, "transparency.yaml");
  root.only({"study", "description", "seed", "subjects", "conditions", "targets", "repetitions",
             "start_posture_deg", "onset", "movement_time", "record_time", "timestep",
             "exoskeleton_misalignment", "tracker", "movement_start_fraction", "subject", "sensitivity"});
  TransparencyStudy s;
  s.name = root.text("study");
  s.description = root.text("description");
  s.seed = static_cast<std::uint64_t>(root.integer("seed", 0, 1 << 30));
  s.subjects = read_subjects(root.child("subjects"), subjects_override);
  s.conditions = root.choices("conditions", kConditions);
  if (std::find(s.conditions.begin(), s.conditions.end(), "free") == s.conditions.end()) {
    throw std::invalid_argument(root.file() + ": conditions must include free, the reference of every comparison");
  }
  for (const ConfigNode& t : root.child("targets").items()) {
    t.only({"name", "offset"});
    s.targets.push_back({t.text("name"), vec3(t.numbers("offset", 3, -0.4, 0.4))});
    if (s.targets.back().offset.norm() < 0.02) {
      throw std::invalid_argument(root.file() + ": target '" + s.targets.back().name +
                                  "': offset is shorter than 2 cm, too short a reach to measure");
    }
  }
  if (s.targets.empty()) throw std::invalid_argument(root.file() + ": targets: at least one target is needed");
  s.repetitions = repetitions_override > 0 ? repetitions_override : root.integer("repetitions", 1, 100);
  if (repetitions_override > 100) throw std::invalid_argument("--repetitions: at most 100");
  const auto q = root.numbers("start_posture_deg", 4, -90, 150);
  for (int i = 0; i < 4; ++i) s.start_posture[i] = deg2rad(q[i]);
  s.onset = root.number("onset", 0.2, 5.0);
  s.movement_time = root.number("movement_time", 0.3, 3.0);
  s.record_time = root.number("record_time", s.movement_time, 10.0);
  s.timestep = root.number("timestep", 1e-5, 1e-3);
  s.exo_misalignment = vec3(root.numbers("exoskeleton_misalignment", 3, -0.05, 0.05));
  const ConfigNode tr = root.child("tracker");
  tr.only({"rate", "noise", "latency"});
  s.tracker.rate = tr.number("rate", 20, 1000);
  s.tracker.noise = tr.number("noise", 0, 0.01);
  s.tracker.latency = tr.number("latency", 0, 0.1);
  const double per_ms = 1000.0 / s.tracker.rate;
  if (std::abs(per_ms - std::round(per_ms)) > 1e-9) {
    throw std::invalid_argument(root.file() + ": tracker.rate = " + fmt("%g", s.tracker.rate) +
                                " Hz: the sample period must be a whole number of milliseconds (the ABLE's tick)");
  }
  s.start_fraction = root.number("movement_start_fraction", 0.01, 0.5);
  s.adaptation = detail::read_reaching_subject(root.child("subject"), s.subject, s.shoulder);
  if (root.has("sensitivity")) s.sensitivity = read_sensitivity(root.child("sensitivity"));
  s.config_yaml = root.dump();
  // Every subject must reach every target from the start.
  for (const SubjectSpec& subject : s.subjects) {
    const ReachStart st = reach_start(s, subject);
    const model::ChainGeometry g = wrist_chain(subject);
    for (const ReachTarget& t : s.targets) {
      if (!arm_ik(s.shoulder, g, st.wrist + t.offset, st.swivel)) {
        throw std::invalid_argument(root.file() + ": target '" + t.name + "' is out of reach for " + subject.name);
      }
    }
  }
  return s;
}

ReachStart reach_start(const TransparencyStudy& s, const SubjectSpec& subject) {
  const model::ChainGeometry g = wrist_chain(subject);
  return {arm_tip(s.shoulder, g, s.start_posture), model::chain_swivel(g, s.start_posture)};
}

ShoulderMisalignment transparency_misalignment(const TransparencyStudy& s) {
  ShoulderMisalignment out;
  for (const SubjectSpec& subject : s.subjects) {
    const ReachStart st = reach_start(s, subject);
    const model::ChainGeometry g = wrist_chain(subject);
    for (const ReachTarget& t : s.targets) {
      // The planned wrist path is the straight line to the target: 11 postures along it.
      for (int i = 0; i <= 10; ++i) {
        const auto q = arm_ik(s.shoulder, g, st.wrist + 0.1 * i * t.offset, st.swivel);
        if (!q) continue;  // not reached: checked on loading for the end points
        out.add((s.exo_misalignment - gh_centre(s.shoulder, *q)).norm());
      }
    }
  }
  out.finish();
  return out;
}

int target_of(const TransparencyStudy& s, int k) { return (k - 1) % static_cast<int>(s.targets.size()); }
int repetition_of(const TransparencyStudy& s, int k) { return (k - 1) / static_cast<int>(s.targets.size()); }

std::vector<Job> transparency_jobs(const TransparencyStudy& s) {
  const int trials = s.repetitions * static_cast<int>(s.targets.size());
  return subject_condition_jobs(s.seed, subject_names(s.subjects), s.conditions, trials, [](const std::string& c) {
    if (c == "free") return std::make_pair(std::string("none"), std::string("none"));
    return std::make_pair(std::string(c == "emu" ? "emu" : "able"), std::string("transparent"));
  });
}

TrialOutput run_reach_trial(const TransparencyStudy& study, const SubjectSpec& subject,
                            const ReachTrialSpec& spec, std::uint64_t seed) {
  const ReachStart start = reach_start(study, subject);
  const ReachTarget& target = study.targets.at(spec.target);
  human::ReachPlan plan;
  plan.start = start.wrist;
  plan.target = start.wrist + target.offset;
  plan.swivel = start.swivel;
  plan.onset = study.onset;
  plan.duration = study.movement_time;
  human::ReachingSubjectParams sp = study.subject;
  sp.noise = subject.motor_noise;
  sp.seed = job_seed(seed, 1);
  sp.gravity_fraction = spec.gravity_fraction;

  SessionConfig c;
  c.robot = spec.robot;
  c.controller = spec.controller;
  c.support_level = spec.support_level;
  c.duration = study.onset + study.record_time;
  c.body_mass = subject.body_mass;
  c.height = subject.height;
  c.seed = seed;
  c.keep_log = true;
  apply(study.hardware, c);
  SessionParts parts;
  const double dt = study.timestep;
  const Vec3 mis = spec.robot == model::RobotKind::kAble ? study.exo_misalignment : Vec3::Zero();
  const ShoulderSpec shoulder = study.shoulder;
  parts.scene = [dt, mis, shoulder](model::SceneSpec& scene) {
    scene.timestep = dt;
    scene.able_misalignment = mis;
    apply_shoulder(shoulder, scene);
    scene.strap_at_reset = true;  // strapped in at the start posture: no preload
  };
  parts.start_posture = study.start_posture;
  const bool learn = spec.internal_model != nullptr;
  const human::FieldWeights weights = learn ? *spec.internal_model : human::FieldWeights::Zero();
  parts.subject = [plan, sp, dt, learn, weights](const model::RobotModel& arm) {
    return std::make_unique<human::ReachingSubject>(arm, plan, sp, dt, learn ? &weights : nullptr);
  };
  parts.planner = [] { return std::make_unique<rt::HoldPlanner>(0, 0.0, 0.0); };
  // The tracker on the wrist, sampled at its own rate; the recording starts at the go.
  sim::TrackerParams tp = study.tracker;
  tp.seed = job_seed(seed, 2);
  sim::Tracker tracker(tp);
  analysis::Trajectory traj;
  traj.fs = tp.rate;
  const double t_go = study.onset;
  bool first = true;
  parts.sample_period = 1.0 / tp.rate;
  parts.on_sample = [&](const sim::PlantOutput& out) {
    if (!tracker.observe(out.t, out.p_wrist)) return;
    const sim::TrackerReading& r = tracker.latest();
    if (r.t_sample < t_go - 1e-9) return;
    if (first) traj.t0 = r.t_sample - t_go;
    first = false;
    traj.p.push_back(r.p);
  };
  Session session(c, parts);
  const SessionResult r = session.run();
  if (learn && spec.field_error) {
    const auto* subject_ptr = dynamic_cast<const human::ReachingSubject*>(&session.subject());
    *spec.field_error = subject_ptr ? subject_ptr->field_error() : human::FieldWeights::Zero();
  }

  TrialOutput out;
  out.phase = target.name;
  out.t_end = r.sim_time;
  long trips = 0;
  for (const auto& e : r.events) trips += e.cause != safety::Cause::kEnableRequest;
  out.events = r.events;
  out.notices = r.notices;
  out.aborted = trips > 0;
  if (!out.aborted) {
    try {
      out.metrics = reach_metrics(study, traj, plan.target);
    } catch (const std::invalid_argument&) {
      // A movement the metrics cannot measure (e.g. no motion): kept as aborted, with events.
      out.aborted = true;
    }
  }
  out.metrics["rms_cuff_force"] = rms_cuff_force(r);
  out.metrics["peak_cuff_force"] = r.peak_cuff_force;
  out.metrics["target"] = spec.target;
  const char* axis[3] = {"wrist_x", "wrist_y", "wrist_z"};
  for (int i = 0; i < 3; ++i) {
    SignalData sd{axis[i], "m", tp.rate, {}};
    for (const Vec3& p : traj.p) sd.samples.push_back(p[i]);
    out.signals.push_back(std::move(sd));
  }
  if (!r.log.empty()) {
    SignalData f{"cuff_force", "N", 1000.0, {}};
    for (const auto& rec : r.log) f.samples.push_back(rec.cuff_force);
    out.signals.push_back(std::move(f));
  }
  return out;
}

JobFunction transparency_job(const TransparencyStudy& study) {
  return [study](const Job& job, JobContext& ctx) {
    const SubjectSpec& subject = study.subjects.at(job.subject);
    const double trial_time = study.onset + study.record_time;
    // The subject's adaptation, carried from trial to trial of the job.
    const bool adapts = study.adaptation.model != human::AdaptationModel::kNone;
    human::Adaptation adapt(study.adaptation, human::kFieldWeights);
    // A job whose trials are all complete has nothing to rebuild.
    bool all_done = true;
    for (int k = 1; k <= job.trials && all_done; ++k) all_done = ctx.is_completed(k);
    if (all_done) return;
    for (int k = 1; k <= job.trials; ++k) {
      if (ctx.stop_requested()) return;
      // A completed trial is skipped; with adaptation it is simulated again, uncommitted, so that
      // the state it carried is rebuilt exactly.
      if (ctx.is_completed(k) && !adapts) continue;
      ReachTrialSpec spec;
      spec.robot = robot_of(job.condition);
      spec.target = target_of(study, k);
      const human::FieldWeights x = adapt.net();
      human::FieldWeights e = human::FieldWeights::Zero();
      if (adapts) {
        spec.internal_model = &x;
        spec.field_error = &e;
      }
      TrialOutput out = run_reach_trial(study, subject, spec, job_seed(job.seed, k));
      if (adapts) {
        adapt.update(e);
        if (ctx.is_completed(k)) continue;
      }
      out.index = k;
      out.metrics["repetition"] = repetition_of(study, k);
      // Session time from the nominal trial time, so that a resumed run stores the same times.
      out.t_start = (k - 1) * trial_time;
      out.t_end += out.t_start;
      ctx.commit(out);
    }
  };
}

std::map<std::string, std::string> transparency_metric_units() {
  return {{"peak_speed", "m/s"},      {"time_of_peak_speed", "s"}, {"sal", "1"},
          {"sparc", "1"},             {"curvature", "m s"},         {"accuracy", "m"},
          {"rms_cuff_force", "N"},    {"peak_cuff_force", "N"},     {"target", "index"},
          {"repetition", "index"}};
}

TransparencySummary summarize_transparency(const std::vector<ReachRecord>& records) {
  TransparencySummary s;
  // metric -> condition -> (subject, target) -> values
  using Cell = std::map<std::pair<std::string, int>, std::vector<double>>;
  std::map<std::string, std::map<std::string, Cell>> cells;
  std::map<std::string, std::map<std::string, std::vector<double>>> all;
  for (const ReachRecord& r : records) {
    for (const std::string& m : transparency_metrics()) {
      const auto it = r.metrics.find(m);
      if (it == r.metrics.end() || !std::isfinite(it->second)) continue;
      cells[m][r.condition][{r.subject, r.target}].push_back(it->second);
      all[r.condition][m].push_back(it->second);
    }
  }
  for (const auto& [cond, metrics] : all) {
    for (const auto& [m, v] : metrics) s.median[cond][m] = analysis::quantile(v, 0.5);
  }
  // The interaction force, described per condition (zero when free: no change to compute).
  std::map<std::string, std::vector<double>> force;
  for (const ReachRecord& r : records) {
    const auto it = r.metrics.find("rms_cuff_force");
    if (it != r.metrics.end() && std::isfinite(it->second)) force[r.condition].push_back(it->second);
  }
  for (const auto& [cond, v] : force) s.median[cond]["rms_cuff_force"] = analysis::quantile(v, 0.5);
  if (!s.median.count("free")) return s;
  for (const auto& [cond, metrics] : all) {
    if (cond == "free") continue;
    for (const auto& [m, v] : metrics) {
      if (!s.median["free"].count(m)) continue;
      MetricComparison c;
      c.median_free = s.median["free"][m];
      c.median = s.median[cond][m];
      c.absolute_change = c.median - c.median_free;
      c.percent_change = c.median_free != 0 ? analysis::percent_change(c.median_free, c.median) : NAN;
      // Pairs: the mean over repetitions of each subject and target, present in both.
      std::vector<double> x, y;
      for (const auto& [key, values] : cells[m][cond]) {
        const auto f = cells[m]["free"].find(key);
        if (f == cells[m]["free"].end()) continue;
        x.push_back(analysis::mean_se(f->second).mean);
        y.push_back(analysis::mean_se(values).mean);
      }
      c.pairs = static_cast<int>(x.size());
      bool nonzero = false;
      for (size_t i = 0; i < x.size(); ++i) nonzero = nonzero || x[i] != y[i];
      if (nonzero) {
        c.test = analysis::wilcoxon_signed_rank(y, x);
        c.tested = true;
      }
      s.vs_free[cond][m] = c;
    }
  }
  return s;
}

std::vector<ClaimCheck> transparency_claims(const TransparencySummary& s) {
  std::vector<ClaimCheck> out;
  const char* src = "seed 004, section III-B, Figs. 5 and 6";
  const auto emu_it = s.vs_free.find("emu");
  if (emu_it == s.vs_free.end()) return out;
  const auto& emu = emu_it->second;
  const std::pair<const char*, const char*> small[] = {{"peak_speed", "peak speed"},
                                                       {"time_of_peak_speed", "time of peak speed"},
                                                       {"sal", "smoothness (SAL)"},
                                                       {"curvature", "curvature"}};
  int id = 1;
  for (const auto& [m, label] : small) {
    const auto it = emu.find(m);
    if (it == emu.end()) continue;
    const double pc = it->second.percent_change;
    out.push_back({"transparency." + std::to_string(id++),
                   std::string("The EMU changes ") + label + " by less than 15 % from free reaching", src,
                   fmt("%+.1f %%", pc) + fmt(" (p = %.2g)", it->second.test.p_value),
                   std::isfinite(pc) && std::abs(pc) < 15});
  }
  if (const auto it = emu.find("accuracy"); it != emu.end()) {
    const double d = it->second.absolute_change * 1000;
    out.push_back({"transparency.5",
                   "The EMU affects accuracy more, but by a few millimetres (paper: about 3 mm)", src,
                   fmt("%+.2f mm", d) + fmt(" (%+.0f %%)", it->second.percent_change), std::abs(d) <= 5});
  }
  // Free against the EMU: significant differences (Fig. 5 marks p < 1e-3).
  {
    std::string sig;
    int n = 0;
    for (const std::string& m : transparency_metrics()) {
      const auto it = emu.find(m);
      if (it == emu.end() || m == "sparc" || !it->second.tested) continue;
      if (it->second.test.p_value < 1e-3) {
        sig += (n ? ", " : "") + m;
        ++n;
      }
    }
    out.push_back({"transparency.6",
                   "Reaching in the EMU differs significantly from free reaching (Wilcoxon, p < 0.001)", src,
                   n ? std::to_string(n) + " of 5 metrics: " + sig : "no metric with p < 0.001", n > 0});
  }
  const auto exo_it = s.vs_free.find("exoskeleton");
  if (exo_it != s.vs_free.end()) {
    const auto& exo = exo_it->second;
    double sum_emu = 0, sum_exo = 0;
    int less = 0, n = 0;
    std::string not_less;
    for (const std::string& m : transparency_metrics()) {
      if (m == "sparc" || !emu.count(m) || !exo.count(m)) continue;
      const double a = std::abs(emu.at(m).percent_change), b = std::abs(exo.at(m).percent_change);
      if (!std::isfinite(a) || !std::isfinite(b)) continue;
      sum_emu += a;
      sum_exo += b;
      ++n;
      if (a < b) {
        ++less;
      } else {
        not_less += (not_less.empty() ? "" : ", ") + m;
      }
    }
    if (n > 0) {
      out.push_back({"transparency.7",
                     "The EMU changes the metrics less than the exoskeleton (all but curvature in the paper)",
                     "seed 004, section III-B, Fig. 6",
                     std::to_string(less) + " of " + std::to_string(n) + " metrics" +
                         (not_less.empty() ? "" : " (not: " + not_less + ")"),
                     less >= n - 1});
      const double ratio = sum_emu > 0 ? sum_exo / sum_emu : INFINITY;
      out.push_back({"transparency.8",
                     "The EMU's changes are two to four times smaller than the exoskeleton's (mean |% change| of "
                     "the five metrics)",
                     "seed 004, section III-B, Fig. 6",
                     fmt("ratio %.2f", ratio) + fmt(" (EMU %.1f %%", sum_emu / n) + fmt(", exoskeleton %.1f %%)", sum_exo / n),
                     ratio >= 2 && ratio <= 4});
    }
  }
  // The paper's first reason for the exoskeleton's larger effect: more points of attachment
  // through which force reaches the arm.
  const auto& med = s.median;
  if (med.count("emu") && med.count("exoskeleton") && med.at("emu").count("rms_cuff_force") &&
      med.at("exoskeleton").count("rms_cuff_force")) {
    const double a = med.at("emu").at("rms_cuff_force"), b = med.at("exoskeleton").at("rms_cuff_force");
    out.push_back({"transparency.9",
                   "The EMU loads the arm less than the exoskeleton during the reaches (median RMS interaction force)",
                   "seed 004, section III-B (attachment at one point against several)",
                   fmt("EMU %.2f N", a) + fmt(", exoskeleton %.2f N", b), a < b});
  }
  return out;
}

std::vector<ClaimCheck> transparency_claims_in_memory(const TransparencyStudy& s, int workers) {
  MemorySink sink;
  run_in_memory(transparency_jobs(s), transparency_job(s), workers, "transparency", sink);
  // The records as reach_records() reads them from a store: completed trials only.
  std::vector<ReachRecord> records;
  for (const auto& [job, trial] : sink.trials()) {
    if (trial.aborted || !trial.metrics.count("target")) continue;
    ReachRecord rec;
    rec.condition = job.condition;
    rec.subject = s.subjects.at(job.subject).name;
    rec.target = static_cast<int>(trial.metrics.at("target"));
    rec.repetition = trial.metrics.count("repetition") ? static_cast<int>(trial.metrics.at("repetition")) : 0;
    rec.metrics = trial.metrics;
    records.push_back(std::move(rec));
  }
  return transparency_claims(summarize_transparency(records));
}

}  // namespace armrehab::protocol
