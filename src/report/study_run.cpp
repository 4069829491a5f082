#include "armrehab/report/study_run.hpp"

#include <filesystem>
#include <memory>
#include <stdexcept>

#include "armrehab/report/study_loader.hpp"
#include "armrehab/report/study_report.hpp"
#include "armrehab/store/study_sink.hpp"

namespace armrehab::report {

StudyRunResult run_study(const std::string& name, const StudyRunOptions& o) {
  StudyLoadOptions lo;
  lo.subjects = o.subjects;
  lo.repetitions = o.repetitions;
  lo.extensions = o.extensions;
  lo.trials_scale = o.trials_scale;
  lo.hardware = o.hardware;
  const LoadedStudy study = load_study(name, o.config, lo);
  StudyRunResult result;
  result.study = study.name;
  result.db = o.db.empty() ? "out/" + study.name + ".db" : o.db;
  const std::filesystem::path dir = std::filesystem::path(result.db).parent_path();
  if (!dir.empty()) std::filesystem::create_directories(dir);
  store::StudyStore store(result.db);
  store::describe_study(store, study.description, study.units);
  store::StudySink sink(store, {study.name, study.config_yaml, o.software_version, study.subjects,
                                protocol::identity(o.hardware)});
  protocol::RunnerOptions ro;
  ro.workers = o.workers;
  ro.progress = o.progress;
  result.run = protocol::run_jobs(study.jobs, study.fn, sink, ro);
  store::add_wall_time(store, result.run.wall_s);
  result.claims = store::to_claims(study.claims(store));
  store.replace_claims(result.claims);
  return result;
}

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

std::vector<protocol::ForceFieldRecord> force_field_records(const store::StudyStore& store) {
  std::vector<protocol::ForceFieldRecord> records;
  store::for_each_complete_trial(store, [&](const std::string& subject, const store::SessionRecord& session,
                                            const store::TrialRecord& t) {
    records.push_back(protocol::force_field_record(subject, session.condition, t.phase, t.index, t.metrics));
  });
  return records;
}

const std::vector<std::string>& study_names() {
  static const std::vector<std::string> names = {"interaction",  "aan",         "transparency",
                                                 "arm_support", "force_field", "workspace_load"};
  return names;
}

}  // namespace armrehab::report
