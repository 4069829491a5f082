// armrehab study interaction
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "armrehab/analysis/descriptive.hpp"
#include "armrehab/protocol/interaction_study.hpp"
#include "armrehab/report/report.hpp"
#include "armrehab/store/study_sink.hpp"
#include "commands.hpp"

#ifndef ARMREHAB_VERSION
#define ARMREHAB_VERSION "unknown"
#endif

namespace armrehab::app {
namespace {

struct StudyOptions {
  std::string config;
  std::string db;
  std::string json;
  int subjects = 0;
  int workers = 0;
  bool quiet = false;
};

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

void prepare_db_dir(const std::string& db) {
  const std::filesystem::path dir = std::filesystem::path(db).parent_path();
  if (!dir.empty()) std::filesystem::create_directories(dir);
}

void print_claims(const std::vector<store::Claim>& claims) {
  for (const auto& c : claims) {
    std::printf("  [%s] %-14s %s\n      ours: %s   (%s)\n", c.holds ? "holds" : "FAILS", c.id.c_str(),
                c.statement.c_str(), c.value.c_str(), c.source.c_str());
  }
}

void study_interaction(const StudyOptions& o) {
  const protocol::InteractionStudy study = protocol::load_interaction_study(o.config, o.subjects);
  const std::string db = o.db.empty() ? "out/" + study.name + ".db" : o.db;
  prepare_db_dir(db);
  store::StudyStore st(db);
  st.set_meta("description", study.description);
  for (const auto& [metric, unit] : protocol::interaction_metric_units()) {
    st.set_meta("metric_unit." + metric, unit);
  }
  store::StudySink sink(st, {study.name, study.config_yaml, ARMREHAB_VERSION, study.subjects});
  protocol::RunnerOptions ro;
  ro.workers = o.workers;
  ro.progress = !o.quiet;
  const protocol::RunReport run =
      protocol::run_jobs(protocol::interaction_jobs(study), protocol::interaction_job(study), sink, ro);
  for (const auto& e : run.errors) std::fprintf(stderr, "armrehab: job failed: %s\n", e.c_str());

  // Claims and summary from what the store holds (this run and earlier ones).
  protocol::MetricsByCondition by_condition;
  for (const auto& session : st.sessions()) {
    for (const auto& t : st.trials(session.id)) {
      if (t.status == store::TrialStatus::kComplete) by_condition[session.condition].push_back(t.metrics);
    }
  }
  const auto claims = store::to_claims(protocol::interaction_claims(by_condition));
  st.replace_claims(claims);

  nlohmann::json out;
  out["study"] = study.name;
  out["db"] = db;
  out["run"] = {{"trials_total", run.trials_total}, {"trials_done", run.trials_done},
                {"trials_skipped", run.trials_skipped}, {"interrupted", run.interrupted},
                {"wall_s", run.wall_s}, {"errors", run.errors}};
  for (const auto& [cond, trials] : by_condition) {
    std::map<std::string, std::vector<double>> values;
    for (const auto& m : trials)
      for (const auto& [k, v] : m) values[k].push_back(v);
    for (const auto& [k, v] : values) {
      const auto s = analysis::mean_se(v);
      out["conditions"][cond][k] = {{"mean", number_or_null(s.mean)}, {"se", number_or_null(s.se)}, {"n", s.n}};
    }
  }
  out["claims"] = nlohmann::json::array();
  for (const auto& c : claims) {
    out["claims"].push_back({{"id", c.id}, {"statement", c.statement}, {"source", c.source},
                             {"value", c.value}, {"holds", c.holds}});
  }
  if (!o.json.empty()) {
    prepare_db_dir(o.json);
    std::ofstream(o.json) << out.dump(2) << "\n";
  }
  if (!o.quiet) {
    std::printf("%s: %ld trials run, %ld already complete, %.1f s; results in %s\n", study.name.c_str(),
                run.trials_done, run.trials_skipped, run.wall_s, db.c_str());
    print_claims(claims);
  }
  if (run.interrupted) throw std::runtime_error("interrupted; rerun the same command to resume");
  if (!run.errors.empty()) throw std::runtime_error(std::to_string(run.errors.size()) + " job(s) failed");
}

// The main job's last step: each study's report, one index linking them with every claim, and
// the claims table on the terminal.
void report_all(const std::string& out, const std::vector<std::string>& dbs) {
  std::vector<std::pair<std::string, std::string>> links;
  std::vector<store::Claim> all;
  for (const std::string& db : dbs) {
    if (!std::filesystem::is_regular_file(db)) throw std::runtime_error(db + ": no such study file");
    store::StudyStore st(db);
    const std::string name = st.meta("study").value_or(std::filesystem::path(db).stem().string());
    report::write_report(report::default_report(st), out + "/" + name);
    links.emplace_back(name, name + "/index.html");
    for (const auto& c : st.claims()) all.push_back(c);
  }
  report::write_combined_index(links, all, out + "/index.html");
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
    c->add_flag("--quiet", o.quiet, "no progress and no summary on the terminal");
  };
  auto* inter = study->add_subcommand("interaction", "The interaction check (studies/interaction_check.yaml)");
  add_common(inter);
  inter->callback([] { study_interaction(o); });

  auto* all = app.add_subcommand("report-all", "Reports of several studies, one index and the claims table");
  static std::string out = "out/report";
  static std::vector<std::string> dbs;
  all->add_option("--out", out, "output directory (default out/report)");
  all->add_option("studies", dbs, "study files (STUDY.db ...)")->required();
  all->callback([] { report_all(out, dbs); });
}

}  // namespace armrehab::app
