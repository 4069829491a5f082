#include "armrehab/protocol/force_field_study.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "armrehab/analysis/descriptive.hpp"
#include "armrehab/analysis/wilcoxon.hpp"
#include "armrehab/control/force_channel.hpp"
#include "armrehab/control/force_field.hpp"
#include "armrehab/protocol/config.hpp"
#include "armrehab/protocol/session.hpp"
#include "armrehab/rt/planner.hpp"
#include "study_util.hpp"

namespace armrehab::protocol {
namespace {

using detail::fmt;
using detail::wrist_chain;

constexpr double kSampleRate = 1000.0;  // the hand and the handle's force, as a manipulandum records them [Hz]
constexpr double kPathRate = 100.0;     // the hand path kept in the store [Hz]

std::vector<ForceFieldPhase> read_phases(const ConfigNode& list, const std::vector<std::string>& environments,
                                         double scale) {
  std::vector<ForceFieldPhase> out;
  for (const ConfigNode& ph : list.items()) {
    ph.only({"name", "environment", "trials"});
    ForceFieldPhase p;
    p.name = ph.text("name");
    p.environment = ph.choice("environment", environments);
    p.trials = std::max(1, static_cast<int>(std::lround(ph.integer("trials", 1, 2000) * scale)));
    out.push_back(p);
  }
  if (out.empty()) throw std::invalid_argument(list.file() + ": " + list.path() + ": at least one phase is needed");
  return out;
}

int block_trials(const std::vector<ForceFieldPhase>& phases) {
  int n = 0;
  for (const auto& p : phases) n += p.trials;
  return n;
}

std::string model_of(const std::string& condition) {
  if (condition == "learning") return "two_state";
  return condition.substr(std::string("recovery_").size());
}

struct Trial {
  TrialOutput out;
  human::FieldWeights error = human::FieldWeights::Zero();
};

Trial run_trial(const ForceFieldStudy& study, const SubjectSpec& subject, const ForceFieldPhase& phase, int k,
                const human::FieldWeights& x, bool learn, std::uint64_t seed) {
  const model::ChainGeometry g = wrist_chain(subject);
  const Vec3 start = arm_tip(study.shoulder, g, study.start_posture);
  const Vec3 target = start + study.radius * force_field_direction(study, k);
  human::ReachPlan plan;
  plan.start = start;
  plan.target = target;
  plan.swivel = model::chain_swivel(g, study.start_posture);
  plan.onset = study.onset;
  plan.duration = study.movement_time;
  human::ReachingSubjectParams sp = study.subject;
  sp.noise = subject.motor_noise;
  sp.seed = job_seed(seed, 1);

  SessionConfig c;
  c.robot = model::RobotKind::kEmu;
  c.duration = study.onset + study.record_time;
  c.body_mass = subject.body_mass;
  c.height = subject.height;
  c.seed = seed;
  apply(study.hardware, c);
  SessionParts parts;
  const double dt = study.timestep;
  const ShoulderSpec shoulder = study.shoulder;
  parts.scene = [dt, shoulder](model::SceneSpec& scene) {
    scene.timestep = dt;
    scene.strap_at_reset = true;
    apply_shoulder(shoulder, scene);
  };
  parts.start_posture = study.start_posture;
  const human::FieldWeights weights = x;
  parts.subject = [plan, sp, dt, weights, learn](const model::RobotModel& arm) {
    return std::make_unique<human::ReachingSubject>(arm, plan, sp, dt, learn ? &weights : nullptr);
  };
  const std::string env = phase.environment;
  const Eigen::Matrix2d B = study.field;
  const double kc = study.channel_stiffness, dc = study.channel_damping;
  parts.controller = [env, B, kc, dc, start, target](const model::RobotModel&) -> std::unique_ptr<control::Controller> {
    if (env == "channel") {
      control::ForceChannelParams p;
      p.start = start;
      p.target = target;
      p.stiffness = kc;
      p.damping = dc;
      return std::make_unique<control::ForceChannelController>(p);
    }
    control::ForceFieldParams p;
    p.field = env == "field" ? B : env == "counter_field" ? Eigen::Matrix2d(-B) : Eigen::Matrix2d::Zero();
    return std::make_unique<control::ForceFieldController>(p);
  };
  parts.planner = [] { return std::make_unique<rt::HoldPlanner>(0, 0.0, 0.0); };
  std::vector<Vec3> hand, force;
  parts.sample_period = 1.0 / kSampleRate;
  parts.on_sample = [&](const sim::PlantOutput& out) {
    if (out.t < study.onset - 1e-9) return;
    hand.push_back(out.p_wrist);
    force.push_back(out.cuff[0].force);
  };
  Session session(c, parts);
  human::ReachingSubject* subject_ptr = dynamic_cast<human::ReachingSubject*>(&session.subject());
  const SessionResult r = session.run();

  Trial t;
  TrialOutput& out = t.out;
  out.phase = phase.name;
  out.t_end = r.sim_time;
  long trips = 0;
  for (const auto& e : r.events) trips += e.cause != safety::Cause::kEnableRequest;
  out.events = r.events;
  out.notices = r.notices;
  out.aborted = trips > 0 || hand.size() < 3;
  if (learn && subject_ptr) t.error = subject_ptr->field_error();
  out.metrics["target"] = (k - 1) % study.targets;
  out.metrics["model_index"] = model_adaptation_index(x, study.field);
  if (!out.aborted) {
    out.metrics["perp_error"] = perpendicular_error_at_peak_speed(hand, kSampleRate, start, target);
    out.metrics["end_error"] = (hand.back() - target).head<2>().norm();
    if (env == "channel") {
      // y = -n . F_cuff (the subject's push), x = -n . B v (the ideal compensation), over the reach.
      const Vec3 d = target - start;
      const Vec3 n = Vec3(-d.y(), d.x(), 0).normalized();
      const size_t last = std::min(hand.size() - 1, static_cast<size_t>((study.movement_time + 0.1) * kSampleRate));
      std::vector<double> xs, ys;
      for (size_t i = 1; i < last; ++i) {
        const Vec3 v = (hand[i + 1] - hand[i - 1]) * (kSampleRate / 2);
        Vec3 bv = Vec3::Zero();
        bv.head<2>() = study.field * v.head<2>();
        xs.push_back(-n.dot(bv));
        ys.push_back(-n.dot(force[i]));
      }
      out.metrics["adaptation_index"] = regression_slope(xs, ys);
    }
  }
  const int step = static_cast<int>(kSampleRate / kPathRate);
  SignalData hx{"hand_x", "m", kPathRate, {}}, hy{"hand_y", "m", kPathRate, {}};
  for (size_t i = 0; i < hand.size(); i += step) {
    hx.samples.push_back(hand[i].x() - start.x());
    hy.samples.push_back(hand[i].y() - start.y());
  }
  out.signals.push_back(std::move(hx));
  out.signals.push_back(std::move(hy));
  return t;
}

}  // namespace

Vec3 force_field_direction(const ForceFieldStudy& s, int k) {
  const double th = 2 * kPi * ((k - 1) % s.targets) / s.targets;
  return Vec3(std::cos(th), std::sin(th), 0);
}

double perpendicular_error_at_peak_speed(const std::vector<Vec3>& p, double fs, const Vec3& start,
                                         const Vec3& target) {
  if (p.size() < 3) throw std::invalid_argument("perpendicular error: needs at least 3 samples");
  const Vec3 d = target - start;
  const Vec3 n = Vec3(-d.y(), d.x(), 0).normalized();
  // The sample of peak horizontal speed (central differences), then n . (p - start).
  size_t best = 1;
  double vmax = -1;
  for (size_t i = 1; i + 1 < p.size(); ++i) {
    const double v = (p[i + 1] - p[i - 1]).head<2>().norm() * fs / 2;
    if (v > vmax) {
      vmax = v;
      best = i;
    }
  }
  return n.dot(p[best] - start);
}

double regression_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double sxy = 0, sxx = 0;
  for (size_t i = 0; i < x.size() && i < y.size(); ++i) {
    sxy += x[i] * y[i];
    sxx += x[i] * x[i];
  }
  return sxx > 0 ? sxy / sxx : NAN;
}

double model_adaptation_index(const human::FieldWeights& x, const Eigen::Matrix2d& field) {
  // W_v: columns v_x (x.segment(0, 3)) and v_y (x.segment(3, 3)), rows x and y.
  // The model predicts f_hat = W phi and compensates -f_hat, so it compensates the field B
  // when W_v = B.
  Eigen::Matrix2d w;
  w << x[0], x[3], x[1], x[4];
  const double cc = (field.array() * field.array()).sum();
  return cc > 0 ? (w.array() * field.array()).sum() / cc : NAN;
}

ForceFieldStudy load_force_field_study(const std::string& path, int subjects_override, double trials_scale) {
  if (!(trials_scale > 0 && trials_scale <= 1)) {
    throw std::invalid_argument("--trials-scale = " + fmt("%g", trials_scale) + " is outside (0, 1]");
  }
  const ConfigNode root = ConfigNode::load_study(path, "force_field.yaml");
  root.only({"study", "description", "seed", "subjects", "targets", "radius", "start_posture_deg", "onset",
             "movement_time", "record_time", "timestep", "field", "channel", "learning", "recovery",
             "recovery_models", "subject", "sensitivity"});
  ForceFieldStudy s;
  s.name = root.text("study");
  s.description = root.text("description");
  s.seed = static_cast<std::uint64_t>(root.integer("seed", 0, 1 << 30));
  s.subjects = read_subjects(root.child("subjects"), subjects_override);
  s.targets = root.integer("targets", 1, 32);
  s.radius = root.number("radius", 0.02, 0.25);
  const auto q = root.numbers("start_posture_deg", 4, -90, 150);
  for (int i = 0; i < 4; ++i) s.start_posture[i] = deg2rad(q[i]);
  s.onset = root.number("onset", 0.2, 5.0);
  s.movement_time = root.number("movement_time", 0.3, 3.0);
  s.record_time = root.number("record_time", s.movement_time, 10.0);
  s.timestep = root.number("timestep", 1e-5, 1e-4);
  const auto f = root.numbers("field", 4, -100, 100);
  s.field << f[0], f[1], f[2], f[3];
  const ConfigNode ch = root.child("channel");
  ch.only({"stiffness", "damping"});
  s.channel_stiffness = ch.number("stiffness", 1, 20000);
  s.channel_damping = ch.number("damping", 0, 500);
  s.learning = read_phases(root.child("learning"), {"null_field", "field", "counter_field", "channel"}, trials_scale);
  s.recovery = read_phases(root.child("recovery"), {"null_field", "field", "counter_field", "channel"}, trials_scale);
  s.recovery_models = root.choices("recovery_models", {"two_state", "one_state"});
  s.adaptation = detail::read_reaching_subject(root.child("subject"), s.subject, s.shoulder);
  if (s.adaptation.model != human::AdaptationModel::kTwoState) {
    throw std::invalid_argument(root.file() + ": subject.adaptation must be two_state (the learning block's model; "
                                "recovery_models lists the recovery block's)");
  }
  if (root.has("sensitivity")) s.sensitivity = read_sensitivity(root.child("sensitivity"));
  s.config_yaml = root.dump();
  for (const SubjectSpec& subject : s.subjects) {
    const model::ChainGeometry g = wrist_chain(subject);
    const Vec3 st = arm_tip(s.shoulder, g, s.start_posture);
    for (int t = 1; t <= s.targets; ++t) {
      if (!arm_ik(s.shoulder, g, st + s.radius * force_field_direction(s, t), model::chain_swivel(g, s.start_posture))) {
        throw std::invalid_argument(root.file() + ": target " + std::to_string(t) + " is out of reach for " + subject.name);
      }
    }
  }
  return s;
}

std::vector<Job> force_field_jobs(const ForceFieldStudy& s) {
  std::vector<std::string> conditions = {"learning"};
  for (const auto& m : s.recovery_models) conditions.push_back("recovery_" + m);
  std::vector<Job> jobs = subject_condition_jobs(s.seed, subject_names(s.subjects), conditions, 1, [](const std::string&) {
    return std::make_pair(std::string("emu"), std::string("force_field"));
  });
  for (Job& j : jobs) j.trials = block_trials(j.condition == "learning" ? s.learning : s.recovery);
  return jobs;
}

JobFunction force_field_job(const ForceFieldStudy& study) {
  return [study](const Job& job, JobContext& ctx) {
    const SubjectSpec& subject = study.subjects.at(job.subject);
    const auto& phases = job.condition == "learning" ? study.learning : study.recovery;
    human::AdaptationParams ap = study.adaptation;
    ap.model = human::adaptation_model_from_string(model_of(job.condition));
    human::Adaptation adapt(ap, human::kFieldWeights);
    const double trial_time = study.onset + study.record_time;
    int k = 0;
    for (const ForceFieldPhase& phase : phases) {
      for (int i = 0; i < phase.trials; ++i) {
        const human::FieldWeights x = adapt.net();
        // The counter-field lasts until the learnt field no longer compensates B.
        if (phase.environment == "counter_field" && model_adaptation_index(x, study.field) <= 0) break;
        if (ctx.stop_requested()) return;
        ++k;
        // A completed trial is simulated again, uncommitted, so that the adaptation it carried
        // is rebuilt exactly on a rerun.
        Trial t = run_trial(study, subject, phase, k, x, true, job_seed(job.seed, k));
        adapt.update(t.error);
        if (ctx.is_completed(k)) continue;
        t.out.index = k;
        t.out.t_start = (k - 1) * trial_time;
        t.out.t_end += t.out.t_start;
        ctx.commit(t.out);
      }
    }
  };
}

std::map<std::string, std::string> force_field_metric_units() {
  return {{"perp_error", "m"}, {"end_error", "m"}, {"adaptation_index", "1"}, {"model_index", "1"}, {"target", "index"}};
}

namespace {

// Per subject, the mean of `value` over the trials of `phase` in `condition` with index rank
// (0-based, within the phase) in [from, to).
std::map<std::string, double> phase_mean(const std::vector<ForceFieldRecord>& records, const std::string& condition,
                                         const std::string& phase, int from, int to, bool index, bool absolute) {
  std::map<std::string, std::vector<ForceFieldRecord>> by_subject;
  for (const auto& r : records) {
    if (r.condition == condition && r.phase == phase) by_subject[r.subject].push_back(r);
  }
  std::map<std::string, double> out;
  for (auto& [subject, rs] : by_subject) {
    std::sort(rs.begin(), rs.end(), [](const auto& a, const auto& b) { return a.index < b.index; });
    const int n = static_cast<int>(rs.size());
    const int a = from < 0 ? std::max(0, n + from) : std::min(from, n);
    const int b = to <= 0 ? std::max(0, n + to) : std::min(to, n);
    double sum = 0;
    int m = 0;
    for (int i = a; i < b; ++i) {
      const double v = index ? rs[i].adaptation_index : rs[i].perp_error;
      if (!std::isfinite(v)) continue;
      sum += absolute ? std::abs(v) : v;
      ++m;
    }
    if (m > 0) out[subject] = sum / m;
  }
  return out;
}

double mean_of(const std::map<std::string, double>& m) {
  if (m.empty()) return NAN;
  double s = 0;
  for (const auto& [k, v] : m) s += v;
  return s / static_cast<double>(m.size());
}

}  // namespace

std::vector<ClaimCheck> force_field_claims(const ForceFieldStudy& study, const std::vector<ForceFieldRecord>& records) {
  std::vector<ClaimCheck> out;
  const int c = study.targets;  // one cycle of targets
  const char* sm = "Shadmehr & Mussa-Ivaldi 1994, J Neurosci 14:3208";
  const double base = mean_of(phase_mean(records, "learning", "baseline", -c, 0, false, true));
  const auto early = phase_mean(records, "learning", "exposure", 0, c, false, false);
  const double early_abs = mean_of(phase_mean(records, "learning", "exposure", 0, c, false, true));
  const double late_abs = mean_of(phase_mean(records, "learning", "exposure", -c, 0, false, true));
  const auto after = phase_mean(records, "learning", "washout", 0, c, false, false);
  if (std::isfinite(base) && std::isfinite(early_abs)) {
    const double ratio = early_abs / base;
    out.push_back({"force_field.1", "The first field trials deviate several times (>= 3x) more than baseline",
                   std::string(sm) + " (Figs. 10-11: early field trials against null-field trials)",
                   fmt("|perp| %.1f mm", early_abs * 1e3) + fmt(" vs baseline %.1f mm", base * 1e3) +
                       fmt(" (%.1fx)", ratio),
                   ratio >= 3});
  }
  if (std::isfinite(early_abs) && std::isfinite(late_abs)) {
    out.push_back({"force_field.2", "The deviation falls during exposure (last cycle at most 80 % of the first)",
                   std::string(sm) + " (learning over the field sets)",
                   fmt("first cycle %.1f mm", early_abs * 1e3) + fmt(", last %.1f mm", late_abs * 1e3) +
                       fmt(" (%.0f %%)", 100 * late_abs / early_abs),
                   late_abs <= 0.8 * early_abs});
  }
  if (!early.empty() && !after.empty() && std::isfinite(base)) {
    const double e = mean_of(early), a = mean_of(after);
    out.push_back({"force_field.3",
                   "The first washout trials deviate opposite to the first field trials (an after-effect larger "
                   "than baseline's deviation)",
                   std::string(sm) + " (after-effects as mirror images of the early field trials)",
                   fmt("early field %+.1f mm", e * 1e3) + fmt(", early washout %+.1f mm", a * 1e3) +
                       fmt(", baseline |perp| %.1f mm", base * 1e3),
                   e * a < 0 && std::abs(a) > base});
  }
  // Spontaneous recovery: per subject, the rise of the adaptation index from the clamp's first
  // quarter to its second half, tested against zero over subjects. A rise, not a level: the
  // measured index carries an offset (lateral forces of the robot's and the arm's own dynamics
  // that correlate with speed), which a decaying one-state subject shows as well.
  struct Rise {
    bool have = false;
    double rise = NAN, late = NAN, p = NAN;
  };
  auto rebound = [&](const std::string& model) {
    const std::string cond = "recovery_" + model;
    std::map<std::string, std::vector<std::pair<int, double>>> clamp;
    for (const auto& r : records) {
      if (r.condition == cond && r.phase == "clamp") clamp[r.subject].push_back({r.index, r.adaptation_index});
    }
    auto mean = [](const std::vector<std::pair<int, double>>& v, size_t a, size_t b) {
      double sum = 0;
      int m = 0;
      for (size_t i = a; i < b && i < v.size(); ++i) {
        if (std::isfinite(v[i].second)) {
          sum += v[i].second;
          ++m;
        }
      }
      return m > 0 ? sum / m : NAN;
    };
    std::vector<double> rises, lates;
    for (auto& [subject, v] : clamp) {
      std::sort(v.begin(), v.end());
      if (v.size() < 2) continue;
      const double first = mean(v, 0, std::max<size_t>(1, v.size() / 4));
      const double late = mean(v, v.size() / 2, v.size());
      if (std::isfinite(first) && std::isfinite(late)) {
        rises.push_back(late - first);
        lates.push_back(late);
      }
    }
    Rise r;
    if (rises.empty()) return r;
    r.have = true;
    double a = 0, b = 0;
    for (size_t i = 0; i < rises.size(); ++i) {
      a += rises[i];
      b += lates[i];
    }
    r.rise = a / static_cast<double>(rises.size());
    r.late = b / static_cast<double>(lates.size());
    bool nonzero = false;
    for (double v : rises) nonzero = nonzero || v != 0;
    if (rises.size() >= 2 && nonzero) {
      const std::vector<double> zero(rises.size(), 0.0);
      r.p = analysis::wilcoxon_signed_rank(rises, zero).p_value;
    }
    return r;
  };
  const Rise two = rebound("two_state"), one = rebound("one_state");
  if (two.have) {
    const bool two_rebounds = two.rise > 0 && two.p < 0.05;
    const bool one_lacks = one.have && !(one.rise > 0 && one.p < 0.05);
    out.push_back({"force_field.4",
                   "In the error clamp after the counter-field the force output rebounds toward the first "
                   "adaptation (two-state: the index rises); the one-state model lacks this",
                   "Smith, Ghazizadeh & Shadmehr 2006, PLoS Biol 4:e179 (Figs. 1 and 4)",
                   fmt("two-state rise %+.3f", two.rise) + fmt(" (p = %.2g", two.p) + fmt(", late index %+.3f)", two.late) +
                       (one.have ? fmt(", one-state rise %+.3f", one.rise) + fmt(" (p = %.2g", one.p) +
                                       fmt(", late index %+.3f)", one.late)
                                 : ", one-state not run"),
                   two_rebounds && one_lacks});
  }
  return out;
}

ForceFieldRecord force_field_record(std::string subject, std::string condition, std::string phase, int index,
                                    const std::map<std::string, double>& metrics) {
  ForceFieldRecord rec;
  rec.subject = std::move(subject);
  rec.condition = std::move(condition);
  rec.phase = std::move(phase);
  rec.index = index;
  const auto pe = metrics.find("perp_error");
  rec.perp_error = pe != metrics.end() ? pe->second : NAN;
  const auto ai = metrics.find("adaptation_index");
  rec.adaptation_index = ai != metrics.end() ? ai->second : NAN;
  return rec;
}

std::vector<ClaimCheck> force_field_claims_in_memory(const ForceFieldStudy& s, int workers) {
  MemorySink sink;
  run_in_memory(force_field_jobs(s), force_field_job(s), workers, "force-field", sink);
  // The records as `armrehab study force-field` reads them from a store: completed trials only.
  std::vector<ForceFieldRecord> records;
  for (const auto& [job, trial] : sink.trials()) {
    if (trial.aborted) continue;
    records.push_back(force_field_record(s.subjects.at(job.subject).name, job.condition, trial.phase, trial.index,
                                         trial.metrics));
  }
  return force_field_claims(s, records);
}

}  // namespace armrehab::protocol
