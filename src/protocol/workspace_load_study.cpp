#include "armrehab/protocol/workspace_load_study.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "armrehab/analysis/descriptive.hpp"
#include "armrehab/model/emu_kinematics.hpp"
#include "armrehab/model/scene.hpp"
#include "armrehab/protocol/config.hpp"
#include "armrehab/protocol/session.hpp"
#include "armrehab/rt/planner.hpp"
#include "study_util.hpp"

namespace armrehab::protocol {
namespace {

using detail::fmt;
using detail::wrist_chain;

Vec3 direction(int k, int n) {
  const double t = 2 * kPi * k / n;
  return Vec3(std::cos(t), std::sin(t), 0);
}

// Whether the wrist at p (world; the GH centre at rest is the origin) is within the arm's and the
// EMU's reach.
bool reachable(const ShoulderSpec& sh, const model::ChainGeometry& g, const Vec3& p, double swivel) {
  static const Vec3 base = model::SceneSpec{}.emu_base;
  return arm_ik(sh, g, p, swivel).has_value() && model::emu::inverse(p - base).has_value();
}

// The distance along d from w0 to the edge of the reach, in 5 mm steps, at most max_d.
double reach_edge(const ShoulderSpec& sh, const model::ChainGeometry& g, const Vec3& w0, const Vec3& d, double swivel,
                  double max_d) {
  double last = 0;
  for (double t = 0.005; t <= max_d + 1e-12; t += 0.005) {
    if (!reachable(sh, g, w0 + t * d, swivel)) break;
    last = t;
  }
  return last;
}

}  // namespace

std::string support_condition(double level) {
  return "support_" + std::to_string(static_cast<int>(std::lround(100 * level)));
}

std::string cohort_of(const std::string& subject) { return subject.substr(0, subject.rfind('_')); }

std::vector<SubjectSpec> workspace_load_subjects(const WorkspaceLoadStudy& s) {
  std::vector<SubjectSpec> out;
  for (const Patient& p : s.patients) out.push_back(p.body);
  return out;
}

WorkspaceLoadStudy load_workspace_load_study(const std::string& path, int subjects_override) {
  const ConfigNode root = ConfigNode::load_study(path, "workspace_load.yaml");
  root.only({"study", "description", "seed", "cohorts", "subjects_per_cohort", "cohort_seed", "supports",
             "directions", "reach", "subject"});
  WorkspaceLoadStudy s;
  s.name = root.text("study");
  s.description = root.text("description");
  s.seed = static_cast<std::uint64_t>(root.integer("seed", 0, 1 << 30));
  s.cohorts = root.choices("cohorts", patient_bands());
  s.subjects_per_cohort = subjects_override > 0 ? subjects_override : root.integer("subjects_per_cohort", 1, 50);
  s.cohort_seed = static_cast<std::uint64_t>(root.integer("cohort_seed", 0, 1 << 30));
  const size_t n_levels = root.child("supports").items().size();
  if (n_levels < 2 || n_levels > 11) throw std::invalid_argument(root.file() + ": supports: 2 to 11 levels");
  s.supports = root.numbers("supports", n_levels, 0.0, 1.0);
  for (size_t i = 1; i < s.supports.size(); ++i) {
    if (!(s.supports[i] < s.supports[i - 1])) {
      throw std::invalid_argument(root.file() + ": supports[" + std::to_string(i) + "] = " +
                                  std::to_string(s.supports[i]) + " is invalid: levels must decrease");
    }
  }
  s.directions = root.integer("directions", 3, 16);
  const ConfigNode sub = root.child("subject");
  sub.only(shoulder_keys());
  s.shoulder = read_shoulder(sub);
  const ConfigNode r = root.child("reach");
  r.only({"start_deg", "edge_fraction", "max_distance", "onset", "movement_time", "hold_time"});
  const auto q = r.numbers("start_deg", 4, -60, 150);
  s.start_posture = sim::Vec4(deg2rad(q[0]), deg2rad(q[1]), deg2rad(q[2]), deg2rad(q[3]));
  s.edge_fraction = r.number("edge_fraction", 0.5, 1.0);
  s.max_distance = r.number("max_distance", 0.05, 0.8);
  s.onset = r.number("onset", 0.1, 2.0);
  s.movement_time = r.number("movement_time", 0.3, 3.0);
  s.hold_time = r.number("hold_time", 0.2, 3.0);
  for (const std::string& c : s.cohorts) {
    const auto& bands = patient_bands();
    const auto band = static_cast<std::uint64_t>(std::find(bands.begin(), bands.end(), c) - bands.begin());
    for (Patient& p : draw_cohort(c, s.subjects_per_cohort, job_seed(s.cohort_seed, 0xc0, band))) {
      s.patients.push_back(std::move(p));
    }
  }
  s.config_yaml = root.dump();
  // The start within the EMU's reach for every subject.
  for (const Patient& p : s.patients) {
    const model::ChainGeometry g = wrist_chain(p.body);
    if (!reachable(s.shoulder, g, arm_tip(s.shoulder, g, s.start_posture), model::chain_swivel(g, s.start_posture))) {
      throw std::invalid_argument(root.file() + ": reach.start_deg is out of the EMU's reach for " + p.body.name);
    }
  }
  return s;
}

ShoulderMisalignment workspace_load_misalignment(const WorkspaceLoadStudy& s) {
  ShoulderMisalignment out;
  for (const Patient& p : s.patients) {
    const model::ChainGeometry g = wrist_chain(p.body);
    const Vec3 w0 = arm_tip(s.shoulder, g, s.start_posture);
    const double swivel = model::chain_swivel(g, s.start_posture);
    out.add(gh_centre(s.shoulder, s.start_posture).norm());
    for (int k = 0; k < s.directions; ++k) {
      const Vec3 d = direction(k, s.directions);
      const Vec3 target = w0 + s.edge_fraction * reach_edge(s.shoulder, g, w0, d, swivel, s.max_distance) * d;
      if (const auto q = arm_ik(s.shoulder, g, target, swivel)) out.add(gh_centre(s.shoulder, *q).norm());
    }
  }
  out.finish();
  return out;
}

std::vector<Job> workspace_load_jobs(const WorkspaceLoadStudy& s) {
  std::vector<std::string> conditions;
  for (double l : s.supports) conditions.push_back(support_condition(l));
  std::vector<Job> jobs = subject_condition_jobs(s.seed, subject_names(workspace_load_subjects(s)), conditions,
                                                 s.directions, [](const std::string&) {
                                                   return std::make_pair(std::string("emu"), std::string("arm_support"));
                                                 });
  return jobs;
}

JobFunction workspace_load_job(const WorkspaceLoadStudy& study) {
  return [study](const Job& job, JobContext& ctx) {
    const Patient& patient = study.patients.at(job.subject);
    const double level = std::stod(job.condition.substr(job.condition.find('_') + 1)) / 100.0;
    const model::ChainGeometry g = wrist_chain(patient.body);
    const Vec3 w0 = arm_tip(study.shoulder, g, study.start_posture);
    const double swivel = model::chain_swivel(g, study.start_posture);
    double t_total = 0;
    for (int k = 1; k <= job.trials; ++k) {
      if (ctx.stop_requested()) return;
      if (ctx.is_completed(k)) continue;
      const Vec3 d = direction(k - 1, study.directions);
      const double edge = reach_edge(study.shoulder, g, w0, d, swivel, study.max_distance);
      human::ReachPlan plan;
      plan.start = w0;
      plan.target = w0 + study.edge_fraction * edge * d;
      plan.swivel = swivel;
      plan.onset = study.onset;
      plan.duration = study.movement_time;
      human::ReachingSubjectParams sp = study.subject;
      sp.noise = patient.body.motor_noise;
      sp.seed = job_seed(job.seed, k, 1);
      sp.gravity_fraction = 1.0 - level;  // the subject anticipates the support
      if (patient.profile.band != "healthy") sp.impairment = patient.impairment;
      const double slowing = patient.profile.precision ? patient.profile.movement_time_scale : 1.0;

      SessionConfig c;
      c.robot = model::RobotKind::kEmu;
      c.controller = "arm_support";
      c.support_level = level;
      c.duration = study.onset + slowing * study.movement_time + study.hold_time;
      c.body_mass = patient.body.body_mass;
      c.height = patient.body.height;
      c.seed = job_seed(job.seed, k, 2);
      apply(study.hardware, c);
      SessionParts parts;
      const ShoulderSpec shoulder = study.shoulder;
      parts.scene = [shoulder](model::SceneSpec& scene) {
        scene.strap_at_reset = true;
        apply_shoulder(shoulder, scene);
      };
      parts.start_posture = study.start_posture;
      const double dt = model::SceneSpec{}.timestep;
      parts.subject = [plan, sp, dt](const model::RobotModel& arm) {
        return std::make_unique<human::ReachingSubject>(arm, plan, sp, dt);
      };
      parts.planner = [] { return std::make_unique<rt::HoldPlanner>(0, 0.0, 0.0); };
      // The farthest point along d, sampled at 100 Hz.
      double best = -1e9;
      Vec3 far = w0;
      parts.sample_period = 0.01;
      parts.on_sample = [&](const sim::PlantOutput& out) {
        const double s = (out.p_wrist - w0).dot(d);
        if (s > best) {
          best = s;
          far = out.p_wrist;
        }
      };
      Session session(c, parts);
      const SessionResult r = session.run();

      TrialOutput out;
      out.phase = "direction_" + std::to_string(k - 1);
      long trips = 0;
      for (const auto& e : r.events) trips += e.cause != safety::Cause::kEnableRequest;
      out.events = r.events;
      out.notices = r.notices;
      out.aborted = trips > 0;
      out.metrics["direction"] = k - 1;
      out.metrics["support"] = level;
      out.metrics["planned"] = (plan.target - w0).norm();
      out.metrics["reach"] = std::max(best, 0.0);
      out.metrics["reach_fraction"] = out.metrics["planned"] > 0 ? std::max(best, 0.0) / out.metrics["planned"] : 0.0;
      out.metrics["far_x"] = far.x();
      out.metrics["far_y"] = far.y();
      out.metrics["far_z"] = far.z();
      out.metrics["safety_trips"] = static_cast<double>(trips);
      out.index = k;
      out.t_start = t_total;
      out.t_end = t_total + r.sim_time;
      t_total = out.t_end;
      ctx.commit(out);
    }
  };
}

std::map<std::string, std::string> workspace_load_metric_units() {
  return {{"direction", "index"}, {"support", "1"},    {"planned", "m"}, {"reach", "m"}, {"reach_fraction", "1"},
          {"far_x", "m"},         {"far_y", "m"},       {"far_z", "m"},   {"safety_trips", "count"}};
}

double polygon_area(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size()) throw std::invalid_argument("polygon_area: x and y differ in length");
  double a = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    const size_t j = (i + 1) % x.size();
    a += x[i] * y[j] - x[j] * y[i];
  }
  return 0.5 * std::abs(a);
}

std::map<std::string, std::map<double, double>> subject_areas(const std::vector<FarthestPoint>& points,
                                                              int directions) {
  // subject -> level -> direction -> point
  std::map<std::string, std::map<double, std::map<int, std::pair<double, double>>>> by;
  for (const FarthestPoint& p : points) by[p.subject][p.support][p.direction] = {p.x, p.y};
  std::map<std::string, std::map<double, double>> out;
  for (const auto& [subject, levels] : by) {
    for (const auto& [level, dirs] : levels) {
      if (static_cast<int>(dirs.size()) != directions) continue;
      std::vector<double> x, y;
      for (const auto& [k, xy] : dirs) {
        x.push_back(xy.first);
        y.push_back(xy.second);
      }
      out[subject][level] = polygon_area(x, y);
    }
  }
  return out;
}

std::vector<WorkArea> work_areas(const std::vector<FarthestPoint>& points, int directions) {
  std::map<std::string, std::map<double, std::vector<double>>> v;
  for (const auto& [subject, levels] : subject_areas(points, directions)) {
    for (const auto& [level, a] : levels) v[cohort_of(subject)][level].push_back(1e4 * a);
  }
  std::vector<WorkArea> out;
  for (const std::string& c : patient_bands()) {
    if (!v.count(c)) continue;
    for (auto it = v[c].rbegin(); it != v[c].rend(); ++it) {
      const analysis::MeanSe m = analysis::mean_se(it->second);
      out.push_back({c, it->first, m.mean, it->second.size() > 1 ? m.se : NAN, static_cast<int>(m.n)});
    }
  }
  return out;
}

std::vector<ClaimCheck> workspace_load_claims(const std::vector<WorkArea>& areas) {
  std::map<std::string, std::vector<const WorkArea*>> by;  // cohort -> levels, decreasing support
  for (const WorkArea& a : areas) by[a.cohort].push_back(&a);
  // The relative loss from the highest to the lowest level.
  auto loss = [&](const std::string& c) {
    const auto& v = by.at(c);
    return 1.0 - v.back()->mean_cm2 / v.front()->mean_cm2;
  };
  // Falls as support falls: no step up by more than the step's combined SE, and the lowest level
  // below the highest by more than twice theirs.
  auto falls = [&](const std::string& c, std::string& why) {
    const auto& v = by.at(c);
    for (size_t i = 1; i < v.size(); ++i) {
      const double se = std::hypot(std::isfinite(v[i]->se_cm2) ? v[i]->se_cm2 : 0.0,
                                   std::isfinite(v[i - 1]->se_cm2) ? v[i - 1]->se_cm2 : 0.0);
      if (v[i]->mean_cm2 > v[i - 1]->mean_cm2 + se) {
        why = fmt(" (rises from %.0f", 100 * v[i - 1]->support) + fmt(" to %.0f %% support)", 100 * v[i]->support);
        return false;
      }
    }
    const double se = std::hypot(std::isfinite(v.front()->se_cm2) ? v.front()->se_cm2 : 0.0,
                                 std::isfinite(v.back()->se_cm2) ? v.back()->se_cm2 : 0.0);
    if (!(v.back()->mean_cm2 < v.front()->mean_cm2 - 2 * se)) {
      why = " (the loss is within twice its standard error)";
      return false;
    }
    return true;
  };
  std::vector<ClaimCheck> out;
  const char* src = "Sukal, Ellis & Dewald 2007, Exp Brain Res; Ellis et al. 2008";
  if (by.count("moderate") && by.count("severe") && by["moderate"].size() >= 2 && by["severe"].size() >= 2) {
    std::string why_m, why_s;
    const bool fm = falls("moderate", why_m), fs = falls("severe", why_s);
    out.push_back({"workspace_load.1", "The work area falls as the support falls, in the moderate and severe cohorts", src,
                   fmt("moderate %.0f", by["moderate"].front()->mean_cm2) + fmt(" -> %.0f cm2", by["moderate"].back()->mean_cm2) +
                       why_m + fmt(", severe %.0f", by["severe"].front()->mean_cm2) +
                       fmt(" -> %.0f cm2", by["severe"].back()->mean_cm2) + why_s,
                   fm && fs});
    const double lm = loss("moderate"), ls = loss("severe");
    out.push_back({"workspace_load.2", "It falls more in the severe than in the moderate cohort", src,
                   fmt("loss %.0f %% severe", 100 * ls) + fmt(" against %.0f %% moderate", 100 * lm), ls > lm});
  }
  if (by.count("healthy") && by["healthy"].size() >= 2) {
    const double lh = loss("healthy");
    out.push_back({"workspace_load.3", "Healthy subjects lose less than 10 % of their work area", src,
                   fmt("loss %.1f %%", 100 * lh) + fmt(" (%.0f", by["healthy"].front()->mean_cm2) +
                       fmt(" -> %.0f cm2)", by["healthy"].back()->mean_cm2),
                   lh < 0.10});
  }
  return out;
}

}  // namespace armrehab::protocol
