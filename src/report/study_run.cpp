#include "armrehab/report/study_run.hpp"

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "armrehab/protocol/aan_study.hpp"
#include "armrehab/protocol/arm_support_study.hpp"
#include "armrehab/protocol/interaction_study.hpp"
#include "armrehab/protocol/transparency_study.hpp"
#include "armrehab/report/study_report.hpp"
#include "armrehab/store/study_sink.hpp"

namespace armrehab::report {
namespace {

// The store, the sink and the runner, shared by every study.
struct Run {
  std::unique_ptr<store::StudyStore> store;
  StudyRunResult result;
};

Run run_jobs_into_store(const StudyRunOptions& o, const std::string& name,
                        const std::string& description, const std::string& config_yaml,
                        const std::vector<protocol::SubjectSpec>& subjects,
                        const std::vector<protocol::Job>& jobs, const protocol::JobFunction& fn,
                        const std::map<std::string, std::string>& units) {
  Run r;
  r.result.study = name;
  r.result.db = o.db.empty() ? "out/" + name + ".db" : o.db;
  const std::filesystem::path dir = std::filesystem::path(r.result.db).parent_path();
  if (!dir.empty()) std::filesystem::create_directories(dir);
  r.store = std::make_unique<store::StudyStore>(r.result.db);
  r.store->set_meta("description", description);
  for (const auto& [metric, unit] : units) r.store->set_meta("metric_unit." + metric, unit);
  store::StudySink sink(*r.store, {name, config_yaml, o.software_version, subjects, protocol::identity(o.hardware)});
  protocol::RunnerOptions ro;
  ro.workers = o.workers;
  ro.progress = o.progress;
  r.result.run = protocol::run_jobs(jobs, fn, sink, ro);
  // The wall time of every run into this store, for the report's facts (as `armrehab study`).
  const double before = std::atof(r.store->meta("wall_time_s").value_or("0").c_str());
  r.store->set_meta("wall_time_s", std::to_string(before + r.result.run.wall_s));
  return r;
}

StudyRunResult finish(Run& r, const std::vector<protocol::ClaimCheck>& checks) {
  r.result.claims = store::to_claims(checks);
  r.store->replace_claims(r.result.claims);
  return std::move(r.result);
}

StudyRunResult interaction(const StudyRunOptions& o) {
  protocol::InteractionStudy study = protocol::load_interaction_study(o.config, o.subjects);
  protocol::set_hardware(study, o.hardware);
  Run r = run_jobs_into_store(o, study.name, study.description, study.config_yaml, study.subjects,
                              protocol::interaction_jobs(study), protocol::interaction_job(study),
                              protocol::interaction_metric_units());
  return finish(r, protocol::interaction_claims(interaction_metrics(*r.store)));
}

StudyRunResult aan(const StudyRunOptions& o) {
  std::vector<std::string> strategies;
  if (o.extensions) strategies = {"EEB", "JBJ", "SJB", "SJB_PJ", "BLEND"};
  protocol::AanStudy study = protocol::load_aan_study(o.config, o.subjects, strategies);
  protocol::set_hardware(study, o.hardware);
  Run r = run_jobs_into_store(o, study.name, study.description, study.config_yaml, study.subjects,
                              protocol::aan_jobs(study), protocol::aan_job(study),
                              protocol::aan_metric_units());
  return finish(r, protocol::aan_claims(study, aan_metrics(*r.store, study.trials)));
}

StudyRunResult transparency(const StudyRunOptions& o) {
  protocol::TransparencyStudy study = protocol::load_transparency_study(o.config, o.subjects, o.repetitions);
  protocol::set_hardware(study, o.hardware);
  Run r = run_jobs_into_store(o, study.name, study.description, study.config_yaml, study.subjects,
                              protocol::transparency_jobs(study), protocol::transparency_job(study),
                              protocol::transparency_metric_units());
  return finish(r, protocol::transparency_claims(protocol::summarize_transparency(reach_records(*r.store))));
}

StudyRunResult arm_support(const StudyRunOptions& o) {
  protocol::ArmSupportStudy study = protocol::load_arm_support_study(o.config, o.subjects);
  protocol::set_hardware(study, o.hardware);
  Run r = run_jobs_into_store(o, study.name, study.description, study.config_yaml, study.subjects,
                              protocol::arm_support_jobs(study), protocol::arm_support_job(study),
                              protocol::arm_support_metric_units());
  return finish(r, protocol::arm_support_claims(study, arm_support_metrics(*r.store)));
}

}  // namespace

protocol::MetricsByCondition interaction_metrics(const store::StudyStore& store) {
  protocol::MetricsByCondition by_condition;
  for (const auto& session : store.sessions()) {
    for (const auto& t : store.trials(session.id)) {
      if (t.status == store::TrialStatus::kComplete) by_condition[session.condition].push_back(t.metrics);
    }
  }
  return by_condition;
}

protocol::TrialMetrics aan_metrics(const store::StudyStore& store, int trials) {
  protocol::TrialMetrics m;
  for (const auto& session : store.sessions()) {
    auto& per_trial = m[session.condition];
    per_trial.resize(static_cast<std::size_t>(trials) + 1);
    for (const auto& t : store.trials(session.id)) {
      if (t.status == store::TrialStatus::kComplete && t.index >= 1 && t.index <= trials) {
        per_trial[static_cast<std::size_t>(t.index)].push_back(t.metrics);
      }
    }
  }
  return m;
}

protocol::SupportMetrics arm_support_metrics(const store::StudyStore& store) {
  std::map<std::int64_t, std::string> names;
  for (const auto& s : store.subjects()) names[s.id] = s.name;
  protocol::SupportMetrics m;
  for (const auto& session : store.sessions()) {
    auto& trials = m[session.condition][names[session.subject_id]];
    for (const auto& t : store.trials(session.id)) {
      if (t.status == store::TrialStatus::kComplete) trials.push_back(t.metrics);
    }
  }
  return m;
}

const std::vector<std::string>& study_names() {
  static const std::vector<std::string> names = {"interaction", "aan", "transparency", "arm_support"};
  return names;
}

StudyRunResult run_study(const std::string& name, const StudyRunOptions& options) {
  if (name == "interaction") return interaction(options);
  if (name == "aan") return aan(options);
  if (name == "transparency") return transparency(options);
  if (name == "arm_support" || name == "arm-support") return arm_support(options);
  throw std::invalid_argument("study: '" + name +
                              "' is not interaction, aan, transparency or arm_support");
}

}  // namespace armrehab::report
