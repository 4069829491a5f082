#include "armrehab/store/study_sink.hpp"

#include <chrono>
#include <cstdio>
#include <optional>
#include <stdexcept>

namespace armrehab::store {
namespace {

std::string subject_json(const protocol::SubjectSpec& s) {
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "{\"body_mass_kg\": %.17g, \"height_m\": %.17g, \"motor_noise\": %.17g}",
                s.body_mass, s.height, s.motor_noise);
  return buf;
}

}  // namespace

StudySink::StudySink(StudyStore& store, StudyInfo info) : store_(store), info_(std::move(info)) {
  std::lock_guard<std::mutex> lock(mutex_);
  // A store from before the record, or a SimHardware one, has no "hardware" key: sim.
  const std::optional<std::string> held = store_.meta("hardware");
  const std::string was = held ? *held : "sim";
  if (was != info_.hardware && (held || !store_.sessions().empty())) {
    throw std::runtime_error("study store " + store_.path() + " holds sessions run on hardware " + was +
                             "; this run is on " + info_.hardware +
                             " (give another --db, or the --hardware and --bus it was run with)");
  }
  if (info_.hardware != "sim" || held) store_.set_meta("hardware", info_.hardware);
  store_.set_meta("study", info_.name);
  store_.set_meta("software_version", info_.software_version);
}

std::int64_t StudySink::subject_id(const protocol::Job& job) {
  if (const auto it = subject_ids_.find(job.subject); it != subject_ids_.end()) return it->second;
  const protocol::SubjectSpec& s = info_.subjects.at(job.subject);
  SubjectRecord r;
  r.name = s.name;
  r.body_mass = s.body_mass;
  r.height = s.height;
  r.parameters_json = subject_json(s);
  return subject_ids_[job.subject] = store_.ensure_subject(r);
}

std::int64_t StudySink::session_id(const protocol::Job& job) {
  if (const auto it = session_ids_.find(job.key); it != session_ids_.end()) return it->second;
  SessionRecord r;
  r.subject_id = subject_id(job);
  r.job_key = job.key;
  r.robot = job.robot;
  r.controller = job.controller;
  r.condition = job.condition;
  r.config_yaml = info_.config_yaml;
  r.software_version = info_.software_version;
  r.seed = job.seed;
  r.created_unix = std::chrono::duration<double>(
                       std::chrono::system_clock::now().time_since_epoch()).count();
  return session_ids_[job.key] = store_.ensure_session(r);
}

std::vector<int> StudySink::open_job(const protocol::Job& job) {
  std::lock_guard<std::mutex> lock(mutex_);
  return store_.completed_indices(session_id(job));
}

std::optional<protocol::GainState> StudySink::resume_gains(const protocol::Job& job) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::int64_t sid = session_id(job);
  const auto st = store_.controller_state(subject_id(job), job.robot, job.condition);
  if (!st || st->session_id != sid) return std::nullopt;
  return protocol::GainState{st->kp, st->kd, st->trial_index};
}

void StudySink::commit(const protocol::Job& job, const protocol::TrialOutput& t) {
  std::lock_guard<std::mutex> lock(mutex_);
  TrialRecord r;
  r.session_id = session_id(job);
  r.index = t.index;
  r.phase = t.phase;
  r.condition = job.condition;
  r.t_start = t.t_start;
  r.t_end = t.t_end;
  r.status = t.aborted ? TrialStatus::kAborted : TrialStatus::kComplete;
  r.metrics = t.metrics;
  for (const auto& s : t.signals) r.signals.push_back({s.channel, s.unit, s.rate_hz, s.samples});
  for (const auto& e : t.events) {
    r.events.push_back({e.t, safety::to_string(e.from), safety::to_string(e.to),
                        safety::to_string(e.cause), e.joint, e.value, e.limit});
  }
  // A controller's notices: no change of safety state, "controller" in both state columns.
  for (const auto& n : t.notices) r.events.push_back({n.t, "controller", "controller", n.what, -1, n.value, n.limit});
  if (t.gains) {
    ControllerState st;
    st.subject_id = subject_id(job);
    st.robot = job.robot;
    st.strategy = job.condition;
    st.kp = t.gains->kp;
    st.kd = t.gains->kd;
    st.trial_index = t.index;
    st.session_id = r.session_id;
    store_.commit_trial(r, &st);
  } else {
    store_.commit_trial(r);
  }
}

std::vector<Claim> to_claims(const std::vector<protocol::ClaimCheck>& checks) {
  std::vector<Claim> out;
  for (const auto& c : checks) out.push_back({c.id, c.statement, c.source, c.value, c.holds});
  return out;
}

}  // namespace armrehab::store
