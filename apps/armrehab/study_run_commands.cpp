// armrehab study interaction
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "armrehab/analysis/descriptive.hpp"
#include "armrehab/protocol/aan_patients.hpp"
#include "armrehab/protocol/aan_study.hpp"
#include "armrehab/protocol/force_field_study.hpp"
#include "armrehab/protocol/arm_support_study.hpp"
#include "armrehab/protocol/interaction_study.hpp"
#include "armrehab/protocol/sweep.hpp"
#include "armrehab/protocol/transparency_study.hpp"
#include "armrehab/report/study_report.hpp"
#include "armrehab/report/study_run.hpp"
#include "armrehab/store/study_sink.hpp"
#include "commands.hpp"
#include "study_runner.hpp"

namespace armrehab::app {
namespace {

void study_interaction(const StudyOptions& o) {
  protocol::InteractionStudy study = protocol::load_interaction_study(o.config, o.subjects);
  protocol::set_hardware(study, o.hardware);
  const StudyRun r = run_study(o, study.name, study.description, study.config_yaml, study.subjects,
                               protocol::interaction_jobs(study), protocol::interaction_job(study),
                               protocol::interaction_metric_units());
  if (!r.store) return;  // an MPI worker rank: rank 0 has the results
  // Claims and summary from what the store holds (this run and earlier ones).
  const protocol::MetricsByCondition by_condition = report::interaction_metrics(*r.store);
  nlohmann::json out;
  for (const auto& [cond, trials] : by_condition) {
    std::map<std::string, std::vector<double>> values;
    for (const auto& m : trials)
      for (const auto& [k, v] : m) values[k].push_back(v);
    for (const auto& [k, v] : values) {
      const auto s = analysis::mean_se(v);
      out["conditions"][cond][k] = {{"mean", number_or_null(s.mean)}, {"se", number_or_null(s.se)}, {"n", s.n}};
    }
  }
  finish_study(o, study.name, r, store::to_claims(protocol::interaction_claims(by_condition)), out);
}

// The sensitivity table of a study: each parameter at both ends of its range on the reduced cohort.
nlohmann::json sensitivity_json(const std::vector<protocol::SensitivityRow>& rows) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& r : rows) {
    a.push_back({{"parameter", r.parameter}, {"low", r.low}, {"high", r.high}, {"source", r.source},
                 {"claims_low", r.claims_low}, {"claims_high", r.claims_high}});
  }
  return a;
}

// A study's --sensitivity: the claims on the reduced cohort with every parameter at its default,
// then the table; both into the summary JSON and the store (the report shows them).
void add_sensitivity(const protocol::SensitivitySpec& spec, const std::string& name, const std::string& config_yaml,
                     const StudyRun& r, const std::function<std::vector<protocol::ClaimCheck>(const std::string&)>& claims_of,
                     nlohmann::json& out) {
  if (spec.parameters.empty()) throw std::invalid_argument("--sensitivity: the configuration has no sensitivity.parameters");
  const std::string dir = std::filesystem::path(r.db).parent_path().string();
  const std::string work = dir.empty() ? std::string(".") : dir;
  const std::string base = work + "/" + name + "_sensitivity_base.yaml";
  std::ofstream(base) << config_yaml;
  nlohmann::json ref = nlohmann::json::array();
  for (const auto& c : claims_of(base))
    if (c.holds) ref.push_back(c.id);
  out["sensitivity_cohort"] = {{"subjects", spec.subjects}, {"claims_at_defaults", ref}};
  out["sensitivity"] = sensitivity_json(protocol::run_sensitivity(spec, config_yaml, work, claims_of));
  r.store->set_meta("sensitivity", nlohmann::json{{"cohort", out["sensitivity_cohort"]}, {"rows", out["sensitivity"]}}.dump());
}

// The robot's shoulder reference against the subject's GH centre, into the summary and the store.
void add_misalignment(const std::string& shoulder, const protocol::ShoulderMisalignment& m, const StudyRun& r,
                      nlohmann::json& out) {
  out["misalignment"] = {{"shoulder", shoulder}, {"mean_mm", 1000 * m.mean}, {"max_mm", 1000 * m.max},
                         {"postures", m.postures}};
  r.store->set_meta("misalignment", out["misalignment"].dump());
}

void study_aan(const StudyOptions& o, bool extensions, bool sensitivity, const std::string& cohort) {
  std::vector<std::string> strategies;
  if (extensions) {
    // The configuration's strategies (the FIXED_PD comparator too), then the two extensions.
    strategies = protocol::load_aan_study(o.config, 0).strategies;
    for (const char* e : {"SJB_PJ", "BLEND"}) {
      if (std::find(strategies.begin(), strategies.end(), e) == strategies.end()) strategies.push_back(e);
    }
  }
  protocol::AanStudy study = protocol::load_aan_study(o.config, cohort.empty() ? o.subjects : 0, strategies);
  // On patients: the subjects replaced by a cohort of the band (docs/patients.md).
  if (!cohort.empty()) protocol::use_patient_cohort(study, cohort, o.subjects > 0 ? o.subjects : 10, study.seed);
  protocol::set_hardware(study, o.hardware);
  const StudyRun r = run_study(o, study.name, study.description, study.config_yaml, study.subjects,
                               protocol::aan_jobs(study), protocol::aan_job(study),
                               protocol::aan_metric_units());
  if (!r.store) return;  // an MPI worker rank: rank 0 has the results
  // Per strategy and trial, every subject's metrics.
  const protocol::TrialMetrics m = report::aan_metrics(*r.store, study.trials);
  // Summary: per strategy, per-trial means over subjects and their standard errors.
  nlohmann::json out;
  for (const auto& [st, per_trial] : m) {
    nlohmann::json& j = out["strategies"][st];
    for (const char* key : {"kp", "kd"}) {
      for (int k = 1; k <= study.trials; ++k) {
        nlohmann::json row = nlohmann::json::array(), se = nlohmann::json::array();
        for (int i = 1; i <= 4; ++i) {
          std::vector<double> v;
          for (const auto& t : per_trial[k]) v.push_back(t.at(key + std::to_string(i)));
          const auto s = v.empty() ? analysis::MeanSe{} : analysis::mean_se(v);
          row.push_back(number_or_null(v.empty() ? NAN : s.mean));
          se.push_back(number_or_null(v.size() > 1 ? s.se : NAN));
        }
        j[key].push_back(row);
        j[std::string(key) + "_se"].push_back(se);
      }
    }
    for (const char* key : {"joint_error", "ee_error", "elbow_error", "contribution"}) {
      for (int k = 1; k <= study.trials; ++k) {
        std::vector<double> v;
        for (const auto& t : per_trial[k]) v.push_back(t.at(key));
        const auto s = v.empty() ? analysis::MeanSe{} : analysis::mean_se(v);
        j[key].push_back(number_or_null(v.empty() ? NAN : s.mean));
        j[std::string(key) + "_se"].push_back(number_or_null(v.size() > 1 ? s.se : NAN));
      }
    }
  }
  // The subject's contribution, trials 1-5 against the 5 before the gain reset (claim aan.8).
  const int slack_end = protocol::slacking_window_end(study);
  const int slack_n = std::min(5, slack_end / 2);
  for (const auto& [st, per_trial] : m) {
    const protocol::ContributionChange c = protocol::contribution_change(m, st, slack_end, slack_n);
    out["slacking"][st] = {{"first_trials", {1, slack_n}}, {"last_trials", {slack_end - slack_n + 1, slack_end}},
                           {"first", number_or_null(c.first)}, {"last", number_or_null(c.last)},
                           {"change", number_or_null(c.change)}, {"change_se", number_or_null(c.se)},
                           {"subjects", c.subjects}};
  }
  // Exoskeleton-to-subject shoulder misalignment over the task's postures.
  add_misalignment(model::to_string(study.shoulder), protocol::aan_misalignment(study), r, out);
  if (sensitivity) {
    const int n = study.sensitivity.subjects;
    add_sensitivity(study.sensitivity, study.name, study.config_yaml, r, [&](const std::string& path) {
      protocol::AanStudy reduced = protocol::load_aan_study(path, n, strategies);
      reduced.hardware = o.hardware;
      return protocol::aan_claims_in_memory(reduced, o.workers);
    }, out);
  }
  if (!cohort.empty()) {
    const auto table = protocol::aan_cohort_table(study, m);
    for (const auto& row : table) {
      out["cohort_table"].push_back({{"cohort", cohort}, {"strategy", row.strategy}, {"kp_mean", number_or_null(row.kp_mean)},
                                     {"joint_error", number_or_null(row.joint_error)},
                                     {"ee_error", number_or_null(row.ee_error)},
                                     {"cuff_force_rms", number_or_null(row.cuff_force_rms)},
                                     {"cuff_force_peak", number_or_null(row.cuff_force_peak)},
                                     {"trials_to_15_percent", row.trials_to_15 > 0 ? nlohmann::json(row.trials_to_15) : nlohmann::json("never")}});
    }
  }
  finish_study(o, study.name, r, store::to_claims(protocol::aan_study_claims(study, m)), out);
}

void study_transparency(const StudyOptions& o, int repetitions, bool sensitivity) {
  protocol::TransparencyStudy study = protocol::load_transparency_study(o.config, o.subjects, repetitions);
  protocol::set_hardware(study, o.hardware);
  const StudyRun r = run_study(o, study.name, study.description, study.config_yaml, study.subjects,
                               protocol::transparency_jobs(study), protocol::transparency_job(study),
                               protocol::transparency_metric_units());
  if (!r.store) return;  // an MPI worker rank: rank 0 has the results
  const protocol::TransparencySummary s = protocol::summarize_transparency(report::reach_records(*r.store));
  // Summary: per condition and metric, the median, and against Free the change, V and p.
  nlohmann::json out;
  for (const auto& [cond, medians] : s.median) {
    for (const auto& [m, med] : medians) {
      nlohmann::json& j = out["conditions"][cond][m];
      j["median"] = number_or_null(med);
      const auto c = s.vs_free.find(cond);
      if (c == s.vs_free.end() || !c->second.count(m)) continue;
      const protocol::MetricComparison& mc = c->second.at(m);
      j["percent_change"] = number_or_null(mc.percent_change);
      j["absolute_change"] = number_or_null(mc.absolute_change);
      j["pairs"] = mc.pairs;
      if (mc.tested) {
        j["v"] = mc.test.v;
        j["p_value"] = mc.test.p_value;
        j["n"] = mc.test.n;
        j["method"] = mc.test.method;
      } else {
        j["v"] = nullptr;
        j["p_value"] = nullptr;
      }
    }
  }
  add_misalignment(model::to_string(study.shoulder.model), protocol::transparency_misalignment(study), r, out);
  if (sensitivity) {
    const int n = study.sensitivity.subjects;
    add_sensitivity(study.sensitivity, study.name, study.config_yaml, r, [&](const std::string& path) {
      protocol::TransparencyStudy reduced = protocol::load_transparency_study(path, n, repetitions);
      reduced.hardware = o.hardware;
      return protocol::transparency_claims_in_memory(reduced, o.workers);
    }, out);
  }
  finish_study(o, study.name, r, store::to_claims(protocol::transparency_claims(s)), out);
}

void study_arm_support(const StudyOptions& o, bool sensitivity) {
  protocol::ArmSupportStudy study = protocol::load_arm_support_study(o.config, o.subjects);
  protocol::set_hardware(study, o.hardware);
  const StudyRun r = run_study(o, study.name, study.description, study.config_yaml, study.subjects,
                               protocol::arm_support_jobs(study), protocol::arm_support_job(study),
                               protocol::arm_support_metric_units());
  if (!r.store) return;  // an MPI worker rank: rank 0 has the results
  const protocol::SupportMetrics m = report::arm_support_metrics(*r.store);
  // Summary: per condition and metric, the median over subjects and trials.
  nlohmann::json out;
  for (const auto& [cond, subjects] : m) {
    std::map<std::string, std::vector<double>> values;
    for (const auto& [subject, trials] : subjects)
      for (const auto& t : trials)
        for (const auto& [k, v] : t) values[k].push_back(v);
    for (const auto& [k, v] : values) {
      out["conditions"][cond][k] = {{"median", number_or_null(analysis::quantile(v, 0.5))}, {"n", v.size()}};
    }
  }
  add_misalignment(model::to_string(study.shoulder.model), protocol::arm_support_misalignment(study), r, out);
  if (sensitivity) {
    const int n = study.sensitivity.subjects;
    add_sensitivity(study.sensitivity, study.name, study.config_yaml, r, [&](const std::string& path) {
      protocol::ArmSupportStudy reduced = protocol::load_arm_support_study(path, n);
      protocol::set_hardware(reduced, o.hardware);
      return protocol::arm_support_claims_in_memory(reduced, o.workers);
    }, out);
  }
  finish_study(o, study.name, r, store::to_claims(protocol::arm_support_claims(study, m)), out);
}

void study_force_field(const StudyOptions& o, double trials_scale, bool sensitivity) {
  protocol::ForceFieldStudy study = protocol::load_force_field_study(o.config, o.subjects, trials_scale);
  protocol::set_hardware(study, o.hardware);
  const StudyRun r = run_study(o, study.name, study.description, study.config_yaml, study.subjects,
                               protocol::force_field_jobs(study), protocol::force_field_job(study),
                               protocol::force_field_metric_units());
  const std::vector<protocol::ForceFieldRecord> records = report::force_field_records(*r.store);
  nlohmann::json trials = nlohmann::json::array();
  for (const protocol::ForceFieldRecord& rec : records) {
    trials.push_back({{"subject", rec.subject}, {"condition", rec.condition}, {"index", rec.index},
                      {"phase", rec.phase}, {"perp_error_mm", number_or_null(rec.perp_error * 1e3)},
                      {"adaptation_index", number_or_null(rec.adaptation_index)}});
  }
  nlohmann::json out;
  out["trials"] = trials;
  // The EMU holds the wrist only: it has no shoulder reference to be misaligned with.
  out["shoulder"] = model::to_string(study.shoulder.model);
  if (sensitivity) {
    const int n = study.sensitivity.subjects;
    add_sensitivity(study.sensitivity, study.name, study.config_yaml, r, [&](const std::string& path) {
      protocol::ForceFieldStudy reduced = protocol::load_force_field_study(path, n, trials_scale);
      reduced.hardware = o.hardware;
      return protocol::force_field_claims_in_memory(reduced, o.workers);
    }, out);
  }
  finish_study(o, study.name, r, store::to_claims(protocol::force_field_claims(study, records)), out);
}

// The main job's last step: each study's report, one index linking them with every claim, and
// the claims table on the terminal.
void report_all(const std::string& out, const std::vector<std::string>& dbs) {
  std::vector<report::ReportPage> pages;
  std::vector<std::string> hrefs;
  std::vector<store::Claim> all;
  for (const std::string& db : dbs) {
    if (!std::filesystem::is_regular_file(db)) throw std::runtime_error(db + ": no such study file");
    store::StudyStore st(db);
    const std::string name = st.meta("study").value_or(std::filesystem::path(db).stem().string());
    pages.push_back(report::study_report(st));
    report::write_report(pages.back(), out + "/" + name);
    hrefs.push_back(name + "/index.html");
    for (const auto& c : st.claims()) all.push_back(c);
  }
  std::vector<report::IndexEntry> entries;
  for (std::size_t i = 0; i < pages.size(); ++i) entries.push_back({&pages[i], hrefs[i]});
  report::write_combined_index(entries, out + "/index.html");
  int holds = 0;
  for (const auto& c : all) holds += c.holds;
  std::printf("\nClaims checked (%d of %zu hold); report: %s/index.html\n", holds, all.size(), out.c_str());
  print_claims(all);
}

}  // namespace

void register_study_run_commands(CLI::App& app) {
  auto* study = app.add_subcommand("study", "Run a study into its study store (resumes on rerun)");
  study->require_subcommand(1);
  static StudyOptions o;
  auto add_common = [](CLI::App* c) {
    c->add_option("--config", o.config, "study YAML (default: the built-in one)");
    c->add_option("--db", o.db, "study store (default: out/<study>.db)");
    c->add_option("--json", o.json, "write the summary JSON here");
    c->add_option("--subjects", o.subjects, "number of subjects (default: the configuration's)")
        ->check(CLI::Range(1, 100));
    c->add_option("--workers", o.workers, "worker threads (default: the number of cores)")
        ->check(CLI::Range(0, 256));
    c->add_option("--shard", o.shard, "K/N: run only every N-th job from the K-th (stores merged by `store merge`)");
    c->add_option("--shard-dir", o.shard_dir, "under mpirun: each node's first rank coordinates the node and writes "
                                              "its own store here (merged by `store merge`)");
    c->add_flag("--quiet", o.quiet, "no progress and no summary on the terminal");
    add_hardware_options(c, o.hardware);
  };
  auto* inter = study->add_subcommand("interaction", "The interaction check (studies/interaction_check.yaml)");
  add_common(inter);
  inter->callback([] { study_interaction(o); });
  auto* aan = study->add_subcommand("aan", "The AAN error-signal comparison of seed 000 (studies/aan_comparison.yaml)");
  add_common(aan);
  static bool extensions = false;
  static bool sensitivity = false;
  aan->add_flag("--extensions", extensions, "also run the extensions SJB_PJ and BLEND");
  aan->add_flag("--sensitivity", sensitivity,
                "also run the sensitivity table (the configuration's sensitivity block, reduced cohort)");
  static std::string cohort;
  aan->add_option("--cohort", cohort, "run on virtual patients of this band (mild, moderate, severe); "
                                      "--subjects then sets the cohort size (default 10)")
      ->check(CLI::IsMember({"mild", "moderate", "severe"}));
  aan->callback([] { study_aan(o, extensions, sensitivity, cohort); });
  auto* tr = study->add_subcommand("transparency",
                                   "The transparency evaluation of seed 004 (studies/transparency.yaml)");
  add_common(tr);
  static int repetitions = 0;
  tr->add_option("--repetitions", repetitions, "repetitions per target (default: the configuration's)")
      ->check(CLI::Range(1, 100));
  tr->add_flag("--sensitivity", sensitivity,
               "also run the sensitivity table (the configuration's sensitivity block, reduced cohort)");
  tr->callback([] { study_transparency(o, repetitions, sensitivity); });
  auto* as = study->add_subcommand("arm-support",
                                   "The arm-weight support validation on the EMU (studies/arm_support.yaml)");
  add_common(as);
  as->add_flag("--sensitivity", sensitivity,
               "also run the sensitivity table (the configuration's sensitivity block, reduced cohort)");
  as->callback([] { study_arm_support(o, sensitivity); });

  auto* ff = study->add_subcommand("force-field",
                                   "The force-field adaptation experiment on the EMU (studies/force_field.yaml)");
  add_common(ff);
  static double trials_scale = 1.0;
  ff->add_option("--trials-scale", trials_scale, "shorten every phase by this factor, in (0, 1] (small runs)");
  ff->add_flag("--sensitivity", sensitivity,
               "also run the sensitivity table (the configuration's sensitivity block, reduced cohort)");
  ff->callback([] { study_force_field(o, trials_scale, sensitivity); });

  auto* all = app.add_subcommand("report-all", "Reports of several studies, one index and the claims table");
  static std::string out = "out/report";
  static std::vector<std::string> dbs;
  all->add_option("--out", out, "output directory (default out/report)");
  all->add_option("studies", dbs, "study files (STUDY.db ...)")->required();
  all->callback([] { report_all(out, dbs); });
}

}  // namespace armrehab::app
