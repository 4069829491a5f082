#include "armrehab/report/study_loader.hpp"

#include <algorithm>
#include <memory>
#include <stdexcept>

#include "armrehab/protocol/aan_patients.hpp"
#include "armrehab/protocol/aan_study.hpp"
#include "armrehab/protocol/arm_support_study.hpp"
#include "armrehab/protocol/force_field_study.hpp"
#include "armrehab/protocol/interaction_study.hpp"
#include "armrehab/protocol/transparency_study.hpp"
#include "armrehab/protocol/workspace_load_study.hpp"
#include "armrehab/report/study_report.hpp"
#include "armrehab/report/study_run.hpp"
#include "armrehab/report/workspace_load_report.hpp"

namespace armrehab::report {
namespace {

// The pieces every study has, from its loaded value (kept alive by the closures).
template <class Study>
LoadedStudy common(const std::shared_ptr<Study>& s, std::vector<protocol::SubjectSpec> subjects,
                   std::vector<protocol::Job> jobs, protocol::JobFunction fn, std::map<std::string, std::string> units) {
  LoadedStudy p;
  p.name = s->name;
  p.description = s->description;
  p.config_yaml = s->config_yaml;
  p.subjects = std::move(subjects);
  p.jobs = std::move(jobs);
  p.fn = std::move(fn);
  p.units = std::move(units);
  return p;
}

}  // namespace

LoadedStudy load_study(const std::string& study, const std::string& config_path, const StudyLoadOptions& o) {
  if (study == "aan") {
    std::vector<std::string> strategies;
    if (o.extensions) {
      // The configuration's strategies (the FIXED_PD comparator too), then the two extensions.
      strategies = protocol::load_aan_study(config_path, 0).strategies;
      for (const char* e : {"SJB_PJ", "BLEND"}) {
        if (std::find(strategies.begin(), strategies.end(), e) == strategies.end()) strategies.push_back(e);
      }
    }
    auto s = std::make_shared<protocol::AanStudy>(protocol::load_aan_study(config_path, o.subjects, strategies));
    const std::string base_name = s->name;
    if (const auto c = o.special.find("subjects.cohort"); c != o.special.end() && c->second != "healthy") {
      protocol::use_patient_cohort(*s, c->second, static_cast<int>(s->subjects.size()), s->seed);
      s->name = base_name;  // one study in the store; the point's tag says which cohort
    }
    protocol::set_hardware(*s, o.hardware);
    LoadedStudy p = common(s, s->subjects, protocol::aan_jobs(*s), protocol::aan_job(*s), protocol::aan_metric_units());
    // On a patient cohort the hypotheses about patients too, as `study aan --cohort` checks them.
    p.claims = [s](const store::StudyStore& st) { return protocol::aan_study_claims(*s, aan_metrics(st, s->trials)); };
    return p;
  }
  if (study == "interaction") {
    auto s = std::make_shared<protocol::InteractionStudy>(protocol::load_interaction_study(config_path, o.subjects));
    protocol::set_hardware(*s, o.hardware);
    LoadedStudy p = common(s, s->subjects, protocol::interaction_jobs(*s), protocol::interaction_job(*s),
                           protocol::interaction_metric_units());
    p.claims = [](const store::StudyStore& st) { return protocol::interaction_claims(interaction_metrics(st)); };
    return p;
  }
  if (study == "transparency") {
    auto s = std::make_shared<protocol::TransparencyStudy>(
        protocol::load_transparency_study(config_path, o.subjects, o.repetitions));
    protocol::set_hardware(*s, o.hardware);
    LoadedStudy p = common(s, s->subjects, protocol::transparency_jobs(*s), protocol::transparency_job(*s),
                           protocol::transparency_metric_units());
    p.signals_for_claims = true;
    p.claims = [](const store::StudyStore& st) {
      return protocol::transparency_claims(protocol::summarize_transparency(reach_records(st)));
    };
    return p;
  }
  if (study == "arm_support" || study == "arm-support") {
    auto s = std::make_shared<protocol::ArmSupportStudy>(protocol::load_arm_support_study(config_path, o.subjects));
    protocol::set_hardware(*s, o.hardware);
    LoadedStudy p = common(s, s->subjects, protocol::arm_support_jobs(*s), protocol::arm_support_job(*s),
                           protocol::arm_support_metric_units());
    p.claims = [s](const store::StudyStore& st) { return protocol::arm_support_claims(*s, arm_support_metrics(st)); };
    return p;
  }
  if (study == "force_field" || study == "force-field") {
    if (!(o.trials_scale > 0 && o.trials_scale <= 1)) {
      throw std::invalid_argument("trials_scale: " + std::to_string(o.trials_scale) + " is outside (0, 1]");
    }
    auto s = std::make_shared<protocol::ForceFieldStudy>(
        protocol::load_force_field_study(config_path, o.subjects, o.trials_scale));
    protocol::set_hardware(*s, o.hardware);
    LoadedStudy p = common(s, s->subjects, protocol::force_field_jobs(*s), protocol::force_field_job(*s),
                           protocol::force_field_metric_units());
    p.claims = [s](const store::StudyStore& st) { return protocol::force_field_claims(*s, force_field_records(st)); };
    return p;
  }
  if (study == "workspace_load" || study == "workspace-load") {
    auto s = std::make_shared<protocol::WorkspaceLoadStudy>(protocol::load_workspace_load_study(config_path, o.subjects));
    protocol::set_hardware(*s, o.hardware);
    // The subjects are the cohorts' patients.
    LoadedStudy p = common(s, protocol::workspace_load_subjects(*s), protocol::workspace_load_jobs(*s),
                           protocol::workspace_load_job(*s), protocol::workspace_load_metric_units());
    p.claims = [s](const store::StudyStore& st) {
      return protocol::workspace_load_claims(protocol::work_areas(workspace_load_points(st), s->directions));
    };
    return p;
  }
  throw std::invalid_argument("study: '" + study +
                              "' is not interaction, aan, transparency, arm_support, force_field or workspace_load");
}

}  // namespace armrehab::report
