#include "armrehab/protocol/aan_study.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>

#include "armrehab/model/chain_ik.hpp"
#include "armrehab/protocol/config.hpp"
#include "armrehab/protocol/path_planner.hpp"
#include "armrehab/protocol/session.hpp"
#include "study_util.hpp"

namespace armrehab::protocol {
namespace {

using detail::vec3;
using detail::fmt;

const std::vector<std::string> kStrategies = {"EEB", "JBJ", "SJB", "SJB_PJ", "BLEND", "FIXED_PD"};

// Decimates a logged channel from the 1 kHz outer rate to 100 Hz.
template <typename Get>
SignalData decimated(const std::string& name, const std::string& unit,
                     const std::vector<rt::TickRecord>& log, Get get) {
  SignalData s{name, unit, 100.0, {}};
  for (size_t i = 0; i < log.size(); i += 10) s.samples.push_back(get(log[i]));
  return s;
}

// A session of the study: the ABLE with the subject (or alone), the AAN controller, the task.
struct TrialSetup {
  SessionConfig config;
  SessionParts parts;
  control::AanController* aan = nullptr;
};

TrialSetup setup(const AanStudy& s, const SubjectSpec& subject, const control::AanParams& params,
                 const control::JointPath& reference, const control::JointPath* intended,
                 const human::AanSubjectParams& sp, std::uint64_t seed,
                 human::AanSubject** subject_slot = nullptr) {
  TrialSetup t;
  t.config.robot = model::RobotKind::kAble;
  t.config.controller = "transparent";  // replaced by the AAN controller below
  t.config.duration = s.trial_duration;
  t.config.body_mass = subject.body_mass;
  t.config.height = subject.height;
  t.config.seed = seed;
  t.config.keep_log = true;
  t.config.with_subject = intended != nullptr;
  apply(s.hardware, t.config);
  const double dt = s.timestep;
  const Vec3 m = s.misalignment;
  const model::ShoulderModel shoulder = s.shoulder;
  const model::ShoulderRhythmParams rhythm = s.rhythm;
  t.parts.scene = [dt, m, shoulder, rhythm](model::SceneSpec& scene) {
    scene.timestep = dt;
    scene.able_misalignment = m;
    scene.shoulder = shoulder;
    scene.rhythm = rhythm;
  };
  t.parts.start_posture = (intended ? intended : &reference)->corners()[0];
  if (intended) {
    t.parts.subject = [intended, sp, dt, subject_slot](const model::RobotModel& arm) {
      auto h = std::make_unique<human::AanSubject>(arm, *intended, sp, dt);
      if (subject_slot) *subject_slot = h.get();
      return h;
    };
  }
  control::AanController** slot = &t.aan;
  t.parts.controller = [params, slot](const model::RobotModel&) {
    auto c = std::make_unique<control::AanController>(params);
    *slot = c.get();
    return c;
  };
  t.parts.planner = [&reference] { return std::make_unique<PathPlanner>(reference); };
  return t;
}

}  // namespace

const char* const kFixedPd = "FIXED_PD";

std::string aan_phase(const AanStudy& s, int k) {
  if (k >= s.relaxed_first && k <= s.relaxed_last) return "relaxed";
  if (k >= s.new_first && k <= s.new_last) return "new_coordination";
  return "active";
}

AanStudy load_aan_study(const std::string& path, int subjects_override,
                        const std::vector<std::string>& strategies_override) {
  const ConfigNode root = ConfigNode::load_study(path, "aan_comparison.yaml");
  root.only({"study", "description", "seed", "subjects", "strategies", "trials", "trial_duration",
             "timestep", "misalignment", "gains", "beta", "phases", "task", "subject", "sensitivity", "fixed_pd"});
  AanStudy s;
  s.name = root.text("study");
  s.description = root.text("description");
  s.seed = static_cast<std::uint64_t>(root.integer("seed", 0, 1 << 30));
  s.subjects = read_subjects(root.child("subjects"), subjects_override);
  s.strategies = root.choices("strategies", kStrategies);
  if (!strategies_override.empty()) {
    for (const auto& st : strategies_override) {
      if (std::find(kStrategies.begin(), kStrategies.end(), st) == kStrategies.end()) {
        throw std::invalid_argument("--strategies: '" + st + "' is not one of EEB, JBJ, SJB, SJB_PJ, BLEND, FIXED_PD");
      }
    }
    s.strategies = strategies_override;
  }
  s.trials = root.integer("trials", 1, 200);
  s.trial_duration = root.number("trial_duration", 1.0, 120.0);
  s.timestep = root.number("timestep", 1e-5, 1e-3);
  s.misalignment = vec3(root.numbers("misalignment", 3, -0.05, 0.05));

  const ConfigNode g = root.child("gains");
  g.only({"kp_init", "kp_min", "kp_max", "kd_min", "kd_max", "gamma", "xi", "blend_weight"});
  s.gains.kp_min = g.number("kp_min", 0, 1000);
  s.gains.kp_max = g.number("kp_max", s.gains.kp_min, 2000);
  s.gains.kp_init = g.number("kp_init", s.gains.kp_min, s.gains.kp_max);
  s.gains.kd_min = g.number("kd_min", 0, 100);
  s.gains.kd_max = g.number("kd_max", s.gains.kd_min, 100);
  s.gains.gamma = VecN::Constant(4, g.number("gamma", 1e-6, 1000));
  s.gains.xi = g.number("xi", 0, 10);
  s.gains.blend_weight = g.number("blend_weight", 0, 1);

  // The comparator: its block is required when it runs.
  if (std::find(s.strategies.begin(), s.strategies.end(), kFixedPd) != s.strategies.end() || root.has("fixed_pd")) {
    const ConfigNode f = root.child("fixed_pd");
    f.only({"kp", "subjects"});
    s.fixed_pd_kp = f.number("kp", s.gains.kp_min, s.gains.kp_max);
    s.fixed_pd_subjects = f.integer("subjects", 1, 1000);
  }

  const ConfigNode b = root.child("beta");
  b.only({"rule", "fraction"});
  s.beta_rule = b.choice("rule", {"calibrated", "paper"});
  s.beta_fraction = b.number("fraction", 1.0, 10.0);

  const ConfigNode ph = root.child("phases");
  ph.only({"relaxed", "zero_gains_after", "new_coordination"});
  const auto relaxed = ph.numbers("relaxed", 2, 1, s.trials);
  const auto fresh = ph.numbers("new_coordination", 2, 1, s.trials);
  s.relaxed_first = static_cast<int>(relaxed[0]);
  s.relaxed_last = static_cast<int>(relaxed[1]);
  s.new_first = static_cast<int>(fresh[0]);
  s.new_last = static_cast<int>(fresh[1]);
  s.zero_gains_after = ph.integer("zero_gains_after", 0, s.trials);
  if (s.relaxed_first > s.relaxed_last || s.new_first > s.new_last) {
    throw std::invalid_argument(root.file() + ": phases: each range must be [first, last]");
  }

  const ConfigNode task = root.child("task");
  task.only({"block_center", "block_size", "swivel_deg", "new_swivel_deg", "segment_time"});
  s.task.block_center = vec3(task.numbers("block_center", 3, -0.8, 0.8));
  s.task.block_size = task.number("block_size", 0.05, 0.5);
  s.task.swivel = deg2rad(task.number("swivel_deg", -90, 90));
  s.task.new_swivel = deg2rad(task.number("new_swivel_deg", -90, 90));
  s.task.segment_time = task.number("segment_time", 0.25, 30);

  const ConfigNode sub = root.child("subject");
  sub.only({"effort", "stiffness", "damping", "delay", "reflex_fraction", "noise_tau",
            "relaxed_effort", "relaxed_scale", "shoulder", "clavicle_length", "rhythm_scale",
            "adaptation", "adaptation_rates"});
  s.shoulder = sub.has("shoulder") ? model::shoulder_model_from_string(sub.text("shoulder"), root.file() + ": subject.shoulder")
                                   : model::ShoulderModel::kRhythm;
  if (sub.has("clavicle_length")) s.rhythm.clavicle_length = sub.number("clavicle_length", 0.10, 0.20);
  if (sub.has("rhythm_scale")) s.rhythm.elevation_scale = sub.number("rhythm_scale", 0.5, 1.5);
  s.active.effort = sub.number("effort", 0, 1.5);
  const auto k = sub.numbers("stiffness", 4, 0, 200);
  const auto d = sub.numbers("damping", 4, 0, 20);
  for (int i = 0; i < 4; ++i) {
    s.active.stiffness[i] = k[i];
    s.active.damping[i] = d[i];
  }
  s.active.delay = sub.number("delay", 0, 0.2);
  s.active.reflex_fraction = sub.number("reflex_fraction", 0, 1);
  s.active.noise_tau = sub.number("noise_tau", 1e-3, 1);
  s.relaxed_effort = sub.number("relaxed_effort", 0, 1.5);
  s.relaxed_scale = sub.number("relaxed_scale", 0, 1);
  // Absent: the subject before adaptation (`none`), as every configuration stored before it means.
  if (sub.has("adaptation")) {
    s.adaptation = detail::read_adaptation(sub);
  } else if (sub.has("adaptation_rates")) {
    throw std::invalid_argument(root.file() + ": subject.adaptation_rates needs subject.adaptation (none, two_state or one_state)");
  }
  if (root.has("sensitivity")) s.sensitivity = read_sensitivity(root.child("sensitivity"));
  s.config_yaml = root.dump();
  if (s.trial_duration + 1e-9 < 4 * s.task.segment_time) {
    throw std::invalid_argument(root.file() + ": trial_duration = " + std::to_string(s.trial_duration) +
                                " is invalid: a trial must cover the outline (4 x segment_time)");
  }
  return s;
}

std::vector<Job> aan_jobs(const AanStudy& s) {
  std::vector<Job> jobs = subject_condition_jobs(s.seed, subject_names(s.subjects), s.strategies, s.trials, [](const std::string& c) {
    return std::make_pair(std::string("able"), std::string(c == kFixedPd ? "fixed_pd" : "aan"));
  });
  // The comparator on the first fixed_pd.subjects subjects only.
  jobs.erase(std::remove_if(jobs.begin(), jobs.end(),
                            [&](const Job& j) { return j.condition == kFixedPd && j.subject >= s.fixed_pd_subjects; }),
             jobs.end());
  return jobs;
}

std::vector<VecN> aan_corners(const AanStudy& s, const SubjectSpec& subject, double phi) {
  const model::Anthropometrics a = model::anthropometrics(subject.body_mass, subject.height);
  const model::SceneSpec scene = model::make_scene(model::RobotKind::kAble, true, a);
  model::ChainGeometry g;
  g.l_ua = a.upper_arm.length;
  g.t_f = Vec3(0, 0, -a.forearm.length) + scene.rod_tip;
  const double h = 0.5 * s.task.block_size;
  const model::ShoulderRhythm rhythm = model::make_shoulder_rhythm(s.rhythm);
  const bool girdle = s.shoulder == model::ShoulderModel::kRhythm;
  // Corners in the frontal face, y to the left, z up: top medial, top lateral, bottom lateral,
  // bottom medial.
  const double dy[4] = {h, -h, -h, h};
  const double dz[4] = {h, h, -h, -h};
  std::vector<VecN> corners;
  for (int k = 0; k < 4; ++k) {
    const Vec3 p = s.task.block_center + Vec3(0, dy[k], dz[k]);
    const auto q = girdle ? model::chain_ik(g, rhythm, p, phi) : model::chain_ik(g, p, phi);
    if (!q) {
      throw std::invalid_argument("aan task: corner " + std::to_string(k + 1) + " of the block is out of reach for " +
                                  subject.name);
    }
    VecN v(4);
    v << (*q)[0], (*q)[1], (*q)[2], (*q)[3];
    corners.push_back(v);
  }
  return corners;
}

std::vector<ClaimCheck> aan_claims_in_memory(const AanStudy& s, int workers) {
  MemorySink sink;
  run_in_memory(aan_jobs(s), aan_job(s), workers, "aan", sink);
  // In subject order, so that each subject keeps its place in every trial's list.
  std::vector<const std::pair<Job, TrialOutput>*> done;
  for (const auto& jt : sink.trials()) done.push_back(&jt);
  std::stable_sort(done.begin(), done.end(), [](const auto* a, const auto* b) { return a->first.subject < b->first.subject; });
  TrialMetrics m;
  for (const auto* jt : done) {
    const auto& [job, trial] = *jt;
    auto& per_trial = m[job.condition];
    per_trial.resize(s.trials + 1);
    if (trial.index >= 1 && trial.index <= s.trials) per_trial[trial.index].push_back(trial.metrics);
  }
  return aan_claims(s, m);
}

ShoulderMisalignment aan_misalignment(const AanStudy& s) {
  const model::ShoulderRhythm rhythm = model::make_shoulder_rhythm(s.rhythm);
  const bool girdle = s.shoulder == model::ShoulderModel::kRhythm;
  ShoulderMisalignment out;
  for (const SubjectSpec& subject : s.subjects) {
    for (const double phi : {s.task.swivel, s.task.swivel + s.task.new_swivel}) {
      const control::JointPath path(aan_corners(s, subject, phi), s.task.segment_time);
      VecN q(4), dq(4);
      for (double t = 0; t < 4 * s.task.segment_time; t += 0.01) {
        path.sample(t, q, dq);
        const Vec3 gh = girdle ? model::gh_offset(rhythm, Eigen::Vector4d(q.head<4>())) : Vec3::Zero();
        out.add((s.misalignment - gh).norm());
      }
    }
  }
  out.finish();
  return out;
}

VecN paper_beta(control::AanStrategy strategy) {
  VecN b = VecN::Constant(4, 0.01);
  if (strategy == control::AanStrategy::kJbj) b << 0.1, 0.1, 0.05, 0.05;
  return b;
}

BetaCalibration calibrate_beta(const AanStudy& s, const SubjectSpec& subject, std::uint64_t seed) {
  const control::JointPath reference(aan_corners(s, subject, s.task.swivel), s.task.segment_time);
  BetaCalibration c;
  for (const bool rigid : {true, false}) {
    control::AanParams p = s.gains;
    p.strategy = control::AanStrategy::kJbj;
    p.beta = VecN::Constant(4, 1.0);
    p.kp_init = rigid ? p.kp_max : p.kp_min;
    TrialSetup t = setup(s, subject, p, reference, nullptr, s.active, seed);
    Session session(t.config, t.parts);
    if (!rigid) t.aan->zero_gains();
    session.run();
    if (rigid) {
      c.z_rigid_joint = t.aan->z_joint();
      c.z_rigid_ee = t.aan->z_ee();
      c.z_rigid_alpha = t.aan->z_alpha();
    } else {
      c.z_transparent_joint = t.aan->z_joint();
      c.z_transparent_ee = t.aan->z_ee();
      c.z_transparent_alpha = t.aan->z_alpha();
    }
  }
  return c;
}

VecN beta_for(const AanStudy& s, control::AanStrategy strategy, const BetaCalibration& c) {
  const double k = s.beta_fraction * s.gains.gamma[0];
  VecN b(4);
  const double mean_joint = c.z_transparent_joint.mean();
  for (int i = 0; i < 4; ++i) {
    switch (strategy) {
      case control::AanStrategy::kEeb: b[i] = k / c.z_transparent_ee; break;
      case control::AanStrategy::kJbj: b[i] = k / c.z_transparent_joint[i]; break;
      case control::AanStrategy::kSjb: b[i] = k / c.z_transparent_alpha; break;
      // Extension: the same elbow signal, weighted per joint by the joint's share of the
      // passive error, so that joints that drift more stiffen faster.
      case control::AanStrategy::kSjbPerJoint:
        b[i] = k / c.z_transparent_alpha * c.z_transparent_joint[i] / mean_joint;
        break;
      case control::AanStrategy::kBlend:
        b[i] = k / (s.gains.blend_weight * c.z_transparent_ee +
                    (1 - s.gains.blend_weight) * c.z_transparent_joint[i]);
        break;
    }
  }
  return b;
}

JobFunction aan_job(const AanStudy& study) {
  return [study](const Job& job, JobContext& ctx) {
    const SubjectSpec& subject = study.subjects.at(job.subject);
    // The comparator records the same error signals with JBJ's per-joint z; its gains never move.
    const bool fixed = job.condition == kFixedPd;
    const control::AanStrategy strategy =
        fixed ? control::AanStrategy::kJbj : control::aan_strategy_from_string(job.condition);
    const control::JointPath reference(aan_corners(study, subject, study.task.swivel),
                                       study.task.segment_time);
    const control::JointPath altered(
        aan_corners(study, subject, study.task.swivel + study.task.new_swivel), study.task.segment_time);
    control::AanParams params = study.gains;
    params.strategy = strategy;
    BetaCalibration cal;
    const bool calibrated = !fixed && study.beta_rule == "calibrated";
    if (calibrated) {
      cal = calibrate_beta(study, subject, job_seed(job.seed, 0));
      params.beta = beta_for(study, strategy, cal);
    } else {
      params.beta = paper_beta(strategy);  // FIXED_PD: never applied
    }
    // The subject's feed-forward scale, carried from trial to trial of the job.
    human::AanFeedforward feedforward(study.adaptation);
    const bool adapts = feedforward.adaptation().enabled();
    bool any_done = false, all_done = true;
    for (int k = 1; k <= job.trials; ++k) {
      any_done = any_done || ctx.is_completed(k);
      all_done = all_done && ctx.is_completed(k);
    }
    if (all_done) return;
    // With adaptation, a resumed job simulates its completed trials again, uncommitted, from the
    // protocol's initial gains, so that the subject's state (and the gains) are rebuilt exactly.
    const bool rebuild = adapts && any_done;
    VecN kp = VecN::Constant(4, fixed ? study.fixed_pd_kp : params.kp_init);
    if (ctx.resume() && !fixed && !rebuild) {
      for (int i = 0; i < 4; ++i) kp[i] = ctx.resume()->kp.at(i);
    }
    for (int k = 1; k <= job.trials; ++k) {
      if (ctx.is_completed(k) && !rebuild) continue;
      if (ctx.stop_requested()) return;
      const std::string phase = aan_phase(study, k);
      human::AanSubjectParams sp = study.active;
      sp.noise = subject.motor_noise;
      sp.seed = job_seed(job.seed, k, 1);
      sp.feedforward_scale = feedforward.scale();
      if (!study.patients.empty() && study.patients.at(job.subject).profile.band != "healthy") {
        sp.impairment = study.patients.at(job.subject).impairment;
      }
      if (phase == "relaxed") {
        sp.effort = study.relaxed_effort;
        for (int i = 0; i < 4; ++i) {
          sp.stiffness[i] *= study.relaxed_scale;
          sp.damping[i] *= study.relaxed_scale;
        }
      }
      const control::JointPath& intended = phase == "new_coordination" ? altered : reference;
      human::AanSubject* human_subject = nullptr;
      TrialSetup t = setup(study, subject, params, reference, &intended, sp, job_seed(job.seed, k), &human_subject);
      Session session(t.config, t.parts);
      t.aan->set_kp(kp);
      const VecN kp_used = t.aan->kp(), kd_used = t.aan->kd();
      const SessionResult r = session.run();
      // The subject's adaptation after the trial: x(n+1) = A x(n) + B e(n).
      const sim::Vec4 e = human_subject->feedforward_error();
      feedforward.update(e);

      TrialOutput out;
      out.index = k;
      out.phase = phase;
      out.t_start = (k - 1) * study.trial_duration;
      out.t_end = out.t_start + r.sim_time;
      const VecN zj = t.aan->z_joint();
      for (int i = 0; i < 4; ++i) {
        const std::string j = std::to_string(i + 1);
        out.metrics["kp" + j] = kp_used[i];
        out.metrics["kd" + j] = kd_used[i];
        out.metrics["z_joint" + j] = zj[i];
        if (!fixed) out.metrics["beta" + j] = params.beta[i];
        out.metrics["ff_scale" + j] = sp.feedforward_scale[i];
        out.metrics["ff_error" + j] = e[i];
      }
      out.metrics["contribution"] = human_subject->contribution();
      out.metrics["joint_error"] = zj.sum();
      out.metrics["ee_error"] = t.aan->z_ee();
      out.metrics["elbow_error"] = t.aan->z_alpha();
      long trips = 0;
      for (const auto& ev : r.events) trips += ev.cause != safety::Cause::kEnableRequest;
      out.metrics["safety_trips"] = static_cast<double>(trips);
      out.metrics["peak_cuff_force"] = r.peak_cuff_force;
      out.metrics["rms_cuff_force"] = rms_cuff_force(r);
      if (k == 1 && calibrated) {
        out.metrics["z_transparent_ee"] = cal.z_transparent_ee;
        out.metrics["z_rigid_ee"] = cal.z_rigid_ee;
        out.metrics["z_transparent_elbow"] = cal.z_transparent_alpha;
        out.metrics["z_rigid_elbow"] = cal.z_rigid_alpha;
      }
      for (int i = 0; i < 4; ++i) {
        const std::string j = std::to_string(i + 1);
        out.signals.push_back(decimated("q" + j, "rad", r.log, [i](const rt::TickRecord& x) { return x.q[i]; }));
        out.signals.push_back(decimated("q_r" + j, "rad", r.log, [i](const rt::TickRecord& x) { return x.q_r[i]; }));
        out.signals.push_back(decimated("tau" + j, "N m", r.log, [i](const rt::TickRecord& x) { return x.tau[i]; }));
      }
      out.events = r.events;
      // Adaptation (eq. 3) at the end of the trial, and the protocol's reset after trial 35; the
      // comparator keeps its gains.
      if (!fixed) {
        t.aan->end_trial();
        if (k == study.zero_gains_after) t.aan->zero_gains();
      }
      kp = t.aan->kp();
      if (ctx.is_completed(k)) continue;  // rebuilt, already stored
      GainState g;
      g.kp.assign(kp.data(), kp.data() + 4);
      const VecN kd = t.aan->kd();
      g.kd.assign(kd.data(), kd.data() + 4);
      g.trial_index = k;
      out.gains = g;
      ctx.commit(out);
    }
  };
}

std::map<std::string, std::string> aan_metric_units() {
  std::map<std::string, std::string> u;
  for (int i = 1; i <= 4; ++i) {
    const std::string j = std::to_string(i);
    u["kp" + j] = "N m/rad";
    u["kd" + j] = "N m s/rad";
    u["z_joint" + j] = "rad (sum over 1 kHz samples)";
    u["beta" + j] = "N m/rad per unit of z";
  }
  u["joint_error"] = "rad (sum over joints and samples)";
  u["ee_error"] = "m (sum over samples)";
  u["elbow_error"] = "rad (sum over samples)";
  for (int i = 1; i <= 4; ++i) {
    const std::string j = std::to_string(i);
    u["ff_scale" + j] = "1 (the subject's feed-forward scale x in the trial)";
    u["ff_error" + j] = "1 (the subject's adaptation error e after the trial)";
  }
  u["contribution"] = "1 (RMS of the subject's feed-forward over RMS of its arm's gravity torque)";
  u["safety_trips"] = "count";
  u["peak_cuff_force"] = "N";
  u["rms_cuff_force"] = "N";
  return u;
}

std::vector<ClaimCheck> aan_claims(const AanStudy& s, const TrialMetrics& m) {
  std::vector<ClaimCheck> out;
  // Mean over subjects (and joints, for "kp") of a metric at trial k for a strategy.
  auto mean_at = [&](const std::string& st, int k, const std::string& metric) {
    const auto it = m.find(st);
    if (it == m.end() || k >= static_cast<int>(it->second.size())) return std::nan("");
    double sum = 0;
    int n = 0;
    for (const auto& trial : it->second[k]) {
      if (metric == "kp") {
        for (int i = 1; i <= 4; ++i) {
          sum += trial.at("kp" + std::to_string(i));
          ++n;
        }
      } else if (const auto f = trial.find(metric); f != trial.end()) {
        sum += f->second;
        ++n;
      }
    }
    return n ? sum / n : std::nan("");
  };
  auto has = [&](const std::string& st) { return m.count(st) > 0; };
  const std::vector<std::string> three = {"EEB", "JBJ", "SJB"};
  const double kp0 = s.gains.kp_init;
  const int r0 = s.relaxed_first - 1, r1 = s.relaxed_last, z1 = s.zero_gains_after, last = s.trials;

  // 1. Trials 1-25: Kp towards transparency.
  {
    bool holds = true, any = false;
    std::string v;
    for (const auto& st : three) {
      if (!has(st)) continue;
      any = true;
      const double x = mean_at(st, r0, "kp");
      holds = holds && x <= 0.15 * kp0;
      v += st + fmt(" %.1f ", x);
    }
    if (any) out.push_back({"aan.1", "In trials 1-25 every strategy lowers Kp towards transparency: mean Kp at trial 25 at most 15 % of its initial value",
                            "seed 000, section IV, Fig. 3", v + fmt("(limit %.1f N m/rad)", 0.15 * kp0), holds});
  }
  // 2. Relaxed: Kp rises over trials 26-30 (gains entering trial 26 against those entering 31);
  // 3. active again: Kp falls over trials 31-35 (gains used in 31 against those used in 35).
  {
    bool up = true, down = true, any = false;
    std::string vu, vd;
    for (const auto& st : three) {
      if (!has(st)) continue;
      any = true;
      const double a = mean_at(st, s.relaxed_first, "kp"), b = mean_at(st, r1 + 1, "kp"),
                   c = mean_at(st, z1, "kp");
      up = up && b > a;
      down = down && c < b;
      vu += st + fmt(" %.1f", a) + fmt(" -> %.1f; ", b);
      vd += st + fmt(" %.1f", b) + fmt(" -> %.1f; ", c);
    }
    if (any) {
      out.push_back({"aan.2", "In trials 26-30 (relaxed) every strategy raises Kp", "seed 000, section IV, Fig. 3",
                     "mean Kp used in trial 26 -> 31: " + vu, up});
      out.push_back({"aan.3", "In trials 31-35 Kp falls again", "seed 000, section IV, Fig. 3",
                     "mean Kp used in trial 31 -> 35: " + vd, down});
    }
  }
  // 4. JBJ gains differ across joints; EEB and SJB identical across joints.
  if (has("JBJ")) {
    double spread = 0;
    for (const auto& trial : m.at("JBJ")[r0]) {
      double lo = 1e300, hi = -1e300;
      for (int i = 1; i <= 4; ++i) {
        lo = std::min(lo, trial.at("kp" + std::to_string(i)));
        hi = std::max(hi, trial.at("kp" + std::to_string(i)));
      }
      spread = std::max(spread, hi - lo);
    }
    bool identical = true;
    for (const std::string st : {"EEB", "SJB"}) {
      if (!has(st)) continue;
      for (const auto& trials : m.at(st))
        for (const auto& trial : trials)
          for (int i = 2; i <= 4; ++i) identical = identical && trial.at("kp" + std::to_string(i)) == trial.at("kp1");
    }
    out.push_back({"aan.4", "JBJ gains differ across joints; EEB and SJB gains are identical across joints",
                   "seed 000, section IV, Fig. 3",
                   fmt("JBJ largest spread across joints at trial 25: %.1f N m/rad; ", spread) +
                       (identical ? "EEB, SJB identical" : "EEB or SJB differ"),
                   spread > 1.0 && identical});
  }
  // 5. Trial 40: Kp(JBJ) > Kp(SJB) > Kp(EEB), EEB near zero.
  if (has("JBJ") && has("SJB") && has("EEB")) {
    const double j = mean_at("JBJ", last, "kp"), sj = mean_at("SJB", last, "kp"), e = mean_at("EEB", last, "kp");
    out.push_back({"aan.5", "At trial 40, Kp(JBJ) > Kp(SJB) > Kp(EEB) (each by at least 1 N m/rad), with EEB near zero (below 10 % of the initial Kp)",
                   "seed 000, section IV, Figs. 3 and 5",
                   fmt("JBJ %.1f, ", j) + fmt("SJB %.1f, ", sj) + fmt("EEB %.1f N m/rad", e),
                   j > sj + 1.0 && sj > e + 1.0 && e < 0.1 * kp0});
  }
  // 6. Trials 36-40: similar end-effector error, joint error EEB > SJB > JBJ.
  if (has("JBJ") && has("SJB") && has("EEB")) {
    auto mean_range = [&](const std::string& st, const std::string& metric) {
      double sum = 0;
      for (int k = s.new_first; k <= s.new_last; ++k) sum += mean_at(st, k, metric);
      return sum / (s.new_last - s.new_first + 1);
    };
    const double ee_e = mean_range("EEB", "ee_error"), ee_j = mean_range("JBJ", "ee_error"),
                 ee_s = mean_range("SJB", "ee_error");
    const double je = mean_range("EEB", "joint_error"), jj = mean_range("JBJ", "joint_error"),
                 js = mean_range("SJB", "joint_error");
    const double ee_ratio = std::max({ee_e, ee_j, ee_s}) / std::min({ee_e, ee_j, ee_s});
    // A rank needs a margin: values within 2 % of each other are a tie, not an order.
    out.push_back({"aan.6", "In trials 36-40 the end-effector error is similar across strategies (largest/smallest below 1.5), while the joint error ranks EEB > SJB > JBJ (each by at least 2 %)",
                   "seed 000, section IV, Fig. 4",
                   fmt("EE error EEB %.1f, ", ee_e) + fmt("SJB %.1f, ", ee_s) + fmt("JBJ %.1f (ratio ", ee_j) +
                       fmt("%.2f); joint error ", ee_ratio) + fmt("EEB %.0f, ", je) + fmt("SJB %.0f, ", js) +
                       fmt("JBJ %.0f", jj),
                   ee_ratio < 1.5 && je > 1.02 * js && js > 1.02 * jj});
  }
  // 7. Kd = 6.67 at Kp = 200.
  for (const auto& [st, trials] : m) {
    if (trials.size() > 1 && !trials[1].empty()) {
      const double kd = trials[1][0].at("kd1");
      out.push_back({"aan.7", "Kd is 6.67 N m s/rad when Kp is 200 N m/rad (the linear map; the paper prints 6.6)",
                     "seed 000, section III-C and eq. 3", fmt("Kd at trial 1: %.4f", kd), std::abs(kd - 20.0 / 3.0) < 1e-9});
      break;
    }
  }
  if (auto c = slacking_claim(m, slacking_window_end(s))) out.push_back(std::move(*c));
  return out;
}

int slacking_window_end(const AanStudy& s) { return s.zero_gains_after > 0 ? s.zero_gains_after : s.trials; }

ContributionChange contribution_change(const TrialMetrics& m, const std::string& condition, int last, int n) {
  ContributionChange c;
  c.first = c.last = c.change = c.se = std::nan("");
  const auto it = m.find(condition);
  if (it == m.end() || n < 1 || last < 2 * n || static_cast<int>(it->second.size()) <= last) return c;
  const auto& per = it->second;
  // Trials 1..n against last - n + 1..last; the subjects present in all of them (the lists' common length).
  size_t subjects = SIZE_MAX;
  for (int k = 1; k <= n; ++k) subjects = std::min({subjects, per[k].size(), per[last - n + k].size()});
  std::vector<double> first, end, change;
  for (size_t j = 0; j < subjects; ++j) {
    double a = 0, b = 0;
    bool ok = true;
    for (int k = 1; k <= n && ok; ++k) {
      const auto& x = per[k][j];
      const auto& y = per[last - n + k][j];
      const auto fa = x.find("contribution"), fb = y.find("contribution");
      ok = fa != x.end() && fb != y.end();
      if (ok) {
        a += fa->second / n;
        b += fb->second / n;
      }
    }
    if (!ok) continue;
    first.push_back(a);
    end.push_back(b);
    change.push_back(b - a);
  }
  if (change.empty()) return c;
  auto mean = [](const std::vector<double>& v) {
    double x = 0;
    for (double y : v) x += y;
    return x / static_cast<double>(v.size());
  };
  c.subjects = static_cast<int>(change.size());
  c.first = mean(first);
  c.last = mean(end);
  c.change = mean(change);
  // SE = SD / sqrt(N) of the per-subject changes.
  if (change.size() > 1) {
    double ss = 0;
    for (double y : change) ss += (y - c.change) * (y - c.change);
    c.se = std::sqrt(ss / static_cast<double>(change.size() - 1) / static_cast<double>(change.size()));
  }
  return c;
}

std::optional<ClaimCheck> slacking_claim(const TrialMetrics& m, int last) {
  // 8. Slacking: under the fixed stiff PD the contribution falls (the mean of the last 5 active
  // trials before the gain reset minus that of the first 5, below -0.01); under each AAN strategy
  // it falls less (a change larger by at least 0.01).
  const int kN = std::min(5, last / 2);
  constexpr double kMargin = 0.01;
  if (kN < 1) return std::nullopt;
  const ContributionChange pd = contribution_change(m, kFixedPd, last, kN);
  if (pd.subjects == 0) return std::nullopt;
  auto text = [](const std::string& name, const ContributionChange& c) {
    return name + fmt(" %.3f", c.first) + fmt(" -> %.3f", c.last) + fmt(" (change %+.3f", c.change) +
           fmt(" +- %.3f, ", c.se) + std::to_string(c.subjects) + " subjects)";
  };
  std::string v = text(kFixedPd, pd);
  bool holds = pd.change < -kMargin, any = false;
  for (const std::string st : {"EEB", "JBJ", "SJB"}) {
    const ContributionChange c = contribution_change(m, st, last, kN);
    if (c.subjects == 0) continue;
    any = true;
    holds = holds && c.change > pd.change + kMargin;
    v += "; " + text(st, c);
  }
  if (!any) return std::nullopt;
  const std::string window = "trials 1-" + std::to_string(kN) + " -> " + std::to_string(last - kN + 1) + "-" +
                             std::to_string(last);
  return ClaimCheck{"aan.8",
                    "Slacking: under a fixed stiff PD (FIXED_PD, the same Kp in every trial; 200 N m/rad by default) the "
                    "subject's own contribution (feed-forward over the task's torque) falls across the trials (the mean "
                    "of the last 5 trials before the gain reset, 31-35, minus that of trials 1-5, below -0.01); under "
                    "each AAN strategy it falls less (a change larger by at least 0.01)",
                    "Emken, Benitez, Sideris, Bobrow & Reinkensmeyer 2007, J Neurophysiol 97:3997 (issue 12)",
                    "contribution, " + window + ": " + v, holds};
}

}  // namespace armrehab::protocol
