// armrehab subject describe: one virtual patient drawn from a band (or read from a profile file).
// armrehab study workspace-load: the work area against abduction loading on the EMU.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "armrehab/protocol/patients.hpp"
#include "armrehab/protocol/workspace_load_study.hpp"
#include "armrehab/report/workspace_load_report.hpp"
#include "armrehab/store/study_store.hpp"
#include "armrehab/store/study_sink.hpp"
#include "commands.hpp"
#include "study_runner.hpp"

namespace armrehab::app {
namespace {

struct DescribeOptions {
  std::string profile;
  long long seed = 1;
  bool json = false;
};

nlohmann::json describe_json(const protocol::Patient& p) {
  const human::ImpairmentParams& ip = p.impairment;
  nlohmann::json j;
  j["band"] = p.profile.band;
  j["name"] = p.body.name;
  j["fugl_meyer"] = p.profile.fugl_meyer;
  j["body_mass_kg"] = p.body.body_mass;
  j["height_m"] = p.body.height;
  j["enabled"] = {{"weakness", p.profile.weakness},
                  {"synergy", p.profile.synergy},
                  {"spasticity", p.profile.spasticity},
                  {"precision", p.profile.precision}};
  for (int i = 0; i < 4; ++i) {
    const std::string n = protocol::joint_name(i);
    j["mas"][n] = p.profile.mas[i];
    j["weakness"][n] = {{"fraction_positive", p.profile.strength_pos[i]},
                        {"fraction_negative", p.profile.strength_neg[i]},
                        {"max_positive_nm", ip.weakness.fraction_pos[i] * ip.weakness.healthy_pos[i]},
                        {"max_negative_nm", ip.weakness.fraction_neg[i] * ip.weakness.healthy_neg[i]},
                        {"healthy_positive_nm", ip.weakness.healthy_pos[i]},
                        {"healthy_negative_nm", ip.weakness.healthy_neg[i]}};
    j["spasticity"][n] = {{"threshold_deg", rad2deg(ip.spasticity.threshold[i])},
                          {"mu_s", ip.spasticity.mu[i]},
                          {"stiffness_nm_per_rad", ip.spasticity.stiffness[i]},
                          {"damping_nms_per_rad", ip.spasticity.damping[i]},
                          {"rest_deg", rad2deg(ip.spasticity.rest[i])}};
  }
  nlohmann::json c = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int k = 0; k < 4; ++k) row.push_back(ip.synergy.coupling(r, k));
    c.push_back(row);
  }
  j["synergy"] = {{"severity", p.profile.synergy_severity}, {"matrix", c},
                  {"order", {"abduction", "flexion", "rotation", "elbow"}}};
  const double scale = p.profile.precision ? p.profile.noise_scale : 1.0;
  j["noise"] = {{"healthy_coefficient", p.body.motor_noise},
                {"scale", scale},
                {"coefficient", p.body.motor_noise * scale},
                {"movement_time_scale", p.profile.precision ? p.profile.movement_time_scale : 1.0}};
  j["reflex_delay_s"] = ip.spasticity.delay;
  return j;
}

void describe(const DescribeOptions& o) {
  if (o.seed < 0) throw std::invalid_argument("--seed " + std::to_string(o.seed) + " is outside [0, 2^62]");
  protocol::Patient p;
  const bool file = o.profile.size() > 5 && (o.profile.ends_with(".yaml") || o.profile.ends_with(".yml"));
  if (file) {
    p = protocol::read_patient(protocol::ConfigNode::load_file(o.profile));
  } else {
    p = protocol::draw_patient(o.profile, static_cast<std::uint64_t>(o.seed));
  }
  const nlohmann::json j = describe_json(p);
  if (o.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("%s patient %s: UE-FM %.0f, %.1f kg, %.2f m\n", p.profile.band.c_str(), p.body.name.c_str(),
              p.profile.fugl_meyer, p.body.body_mass, p.body.height);
  std::printf("  %-10s %5s %10s %10s %12s %10s %14s\n", "joint", "MAS", "strength+", "strength-", "lambda [deg]",
              "k [Nm/rad]", "b [N m s/rad]");
  for (int i = 0; i < 4; ++i) {
    std::printf("  %-10s %5.1f %10.2f %10.2f %12.1f %10.2f %14.2f\n", protocol::joint_name(i), p.profile.mas[i],
                p.profile.strength_pos[i], p.profile.strength_neg[i], rad2deg(p.impairment.spasticity.threshold[i]),
                p.impairment.spasticity.stiffness[i], p.impairment.spasticity.damping[i]);
  }
  std::printf("  synergy: %.2f N m elbow flexion per N m abduction (severity %.2f)\n",
              p.impairment.synergy.coupling(3, 0), p.profile.synergy_severity);
  std::printf("  noise x%.2f, movement time x%.2f\n", p.profile.precision ? p.profile.noise_scale : 1.0,
              p.profile.precision ? p.profile.movement_time_scale : 1.0);
}

void study_workspace_load(const StudyOptions& o) {
  protocol::WorkspaceLoadStudy study = protocol::load_workspace_load_study(o.config, o.subjects);
  protocol::set_hardware(study, o.hardware);
  const StudyRun r = run_study(o, study.name, study.description, study.config_yaml,
                               protocol::workspace_load_subjects(study), protocol::workspace_load_jobs(study),
                               protocol::workspace_load_job(study), protocol::workspace_load_metric_units());
  if (!r.store) return;  // an MPI worker rank: rank 0 has the results
  const std::vector<protocol::WorkArea> areas =
      protocol::work_areas(report::workspace_load_points(*r.store), study.directions);
  nlohmann::json out;
  out["areas"] = nlohmann::json::array();
  for (const auto& a : areas) {
    out["areas"].push_back({{"cohort", a.cohort}, {"support", a.support}, {"area_cm2_mean", number_or_null(a.mean_cm2)},
                            {"area_cm2_se", number_or_null(a.se_cm2)}, {"n", a.n}});
  }
  // The arm-support law's calibrated shoulder centre against the subject's GH centre.
  const protocol::ShoulderMisalignment mis = protocol::workspace_load_misalignment(study);
  out["misalignment"] = {{"shoulder", model::to_string(study.shoulder.model)}, {"mean_mm", 1000 * mis.mean},
                         {"max_mm", 1000 * mis.max}, {"postures", mis.postures}};
  r.store->set_meta("misalignment", out["misalignment"].dump());
  if (!o.quiet) {
    std::printf("  %-9s %8s %12s %8s\n", "cohort", "support", "area [cm2]", "se");
    for (const auto& a : areas) std::printf("  %-9s %7.0f%% %12.1f %8.1f\n", a.cohort.c_str(), 100 * a.support, a.mean_cm2, a.se_cm2);
  }
  finish_study(o, study.name, r, store::to_claims(protocol::workspace_load_claims(areas)), out);
}

}  // namespace

void register_patient_commands(CLI::App& app) {
  // The subject group: created here unless another file created it first.
  CLI::App* subject = nullptr;
  try {
    subject = app.get_subcommand("subject");
  } catch (const CLI::OptionNotFound&) {
    subject = app.add_subcommand("subject", "Virtual subjects and patients");
    subject->require_subcommand(1);
  }
  auto o = std::make_shared<DescribeOptions>();
  auto* d = subject->add_subcommand("describe", "One virtual patient: a band's draw or a profile file");
  d->add_option("--profile", o->profile, "Band (healthy, mild, moderate, severe) or a profile file (.yaml)")
      ->required();
  d->add_option("--seed", o->seed, "Seed of the draw (the same seed, the same patient)");
  d->add_flag("--json", o->json, "Print JSON");
  d->callback([o] { describe(*o); });

  // study workspace-load, in the study group of study_run_commands.cpp (registered before).
  CLI::App* study = app.get_subcommand("study");
  auto w = std::make_shared<StudyOptions>();
  auto* ws = study->add_subcommand("workspace-load",
                                   "The work area against abduction loading on the EMU (studies/workspace_load.yaml)");
  ws->add_option("--config", w->config, "study YAML (default: the built-in one)");
  ws->add_option("--db", w->db, "study store (default: out/<study>.db)");
  ws->add_option("--json", w->json, "write the summary JSON here");
  ws->add_option("--subjects", w->subjects, "subjects per cohort (default: the configuration's)")->check(CLI::Range(1, 50));
  ws->add_option("--workers", w->workers, "worker threads (default: the number of cores)")->check(CLI::Range(0, 256));
  ws->add_flag("--quiet", w->quiet, "no progress and no summary on the terminal");
  ws->add_option("--shard", w->shard, "K/N: run only every N-th job from the K-th (stores merged by `store merge`)");
  ws->add_option("--shard-dir", w->shard_dir, "under mpirun: each node's first rank coordinates the node and writes "
                                              "its own store here (merged by `store merge`)");
  add_hardware_options(ws, w->hardware);
  ws->callback([w] { study_workspace_load(*w); });
}

}  // namespace armrehab::app
