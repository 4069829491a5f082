#include "armrehab/store/merge.hpp"

#include <chrono>
#include <cstring>
#include <filesystem>
#include <set>
#include <sstream>
#include <stdexcept>

namespace armrehab::store {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

// The first field in which two trials differ, or "" when they are identical to the bit.
std::string trial_difference(const TrialRecord& a, const TrialRecord& b, bool signals) {
  if (a.phase != b.phase) return "phase";
  if (a.condition != b.condition) return "condition";
  if (!same_bits(a.t_start, b.t_start) || !same_bits(a.t_end, b.t_end)) return "times";
  if (a.status != b.status) return "status";
  if (a.metrics.size() != b.metrics.size()) return "metrics";
  for (auto i = a.metrics.begin(), j = b.metrics.begin(); i != a.metrics.end(); ++i, ++j) {
    if (i->first != j->first || !same_bits(i->second, j->second)) return "metric " + i->first;
  }
  if (a.events.size() != b.events.size()) return "events";
  for (std::size_t k = 0; k < a.events.size(); ++k) {
    const EventRecord &x = a.events[k], &y = b.events[k];
    if (!same_bits(x.t, y.t) || x.from != y.from || x.to != y.to || x.cause != y.cause || x.joint != y.joint ||
        !same_bits(x.value, y.value) || !same_bits(x.limit, y.limit)) {
      return "event " + std::to_string(k + 1);
    }
  }
  if (!signals) return "";
  if (a.signals.size() != b.signals.size()) return "signals";
  for (std::size_t k = 0; k < a.signals.size(); ++k) {
    const SignalRecord &x = a.signals[k], &y = b.signals[k];
    if (x.channel != y.channel || x.unit != y.unit || !same_bits(x.rate_hz, y.rate_hz) ||
        !same_bits(x.samples, y.samples)) {
      return "signal " + x.channel;
    }
  }
  return "";
}

std::string strip(const std::string& text, const CopyOptions& o) {
  if (!o.strip_prefix || text.compare(0, o.prefix.size(), o.prefix) != 0) return text;
  return text.substr(o.prefix.size());
}

// The first line where two texts differ, quoted, for a one-line message.
std::string first_line_difference(const std::string& a, const std::string& b) {
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool ga = static_cast<bool>(std::getline(sa, la)), gb = static_cast<bool>(std::getline(sb, lb));
    if (!ga && !gb) return "";
    if (!ga) la = "(end)";
    if (!gb) lb = "(end)";
    if (la != lb || !ga || !gb) return "line " + std::to_string(line) + ": '" + la + "' vs '" + lb + "'";
  }
}

// The configurations a store's sessions were run with, each once.
std::set<std::string> configurations(const StudyStore& s) {
  std::set<std::string> out;
  for (const auto& session : s.sessions()) out.insert(session.config_yaml);
  return out;
}

}  // namespace

void check_mergeable(const StudyStore& a, const StudyStore& b) {
  const std::string pair = a.path() + " and " + b.path();
  for (const char* key : {"study", "software_version", "sweep", "hardware"}) {
    // No "hardware" key is a SimHardware store (store::StudyInfo::hardware).
    const std::string none = std::string(key) == "hardware" ? "sim" : "";
    const std::string va = a.meta(key).value_or(none), vb = b.meta(key).value_or(none);
    if (va == vb) continue;
    if (std::string(key) == "sweep") {
      throw std::runtime_error("store merge: " + pair + " are shards of different sweeps (sweep file " +
                               first_line_difference(va, vb) + ")");
    }
    throw std::runtime_error("store merge: " + pair + " differ in " + key + " ('" + va + "' vs '" + vb + "')");
  }
  // A sweep's points have their own configurations: the sweep file above says they agree.
  if (a.meta("sweep")) return;
  const std::set<std::string> ca = configurations(a), cb = configurations(b);
  if (ca.empty() || cb.empty() || ca == cb) return;
  const std::string& xa = *ca.begin();
  const std::string& xb = *cb.begin();
  throw std::runtime_error("store merge: " + pair + " hold different study configurations (" +
                           (ca.size() != cb.size() ? std::to_string(ca.size()) + " vs " + std::to_string(cb.size()) +
                                                         " configurations; first "
                                                   : std::string()) +
                           first_line_difference(xa, xb) + ")");
}

CopyStats copy_sessions(const StudyStore& from, StudyStore& to, const CopyOptions& o) {
  CopyStats stats;
  std::map<std::int64_t, SubjectRecord> subjects;
  for (const auto& s : from.subjects()) subjects[s.id] = s;
  std::map<std::string, SessionRecord> existing;
  for (const auto& s : to.sessions()) existing[s.job_key] = s;
  const long subjects_before = static_cast<long>(to.subjects().size());

  for (const SessionRecord& src : from.sessions()) {
    if (src.job_key.compare(0, o.prefix.size(), o.prefix) != 0) continue;
    const std::string key = strip(src.job_key, o);
    std::string other = to.path();
    if (o.first_seen != nullptr) {
      if (const auto f = o.first_seen->find(src.job_key); f != o.first_seen->end()) other = f->second;
    }
    const std::string where = "job " + key + " in " + from.path() + " and " + other;

    SubjectRecord subject = subjects.at(src.subject_id);
    subject.name = strip(subject.name, o);
    std::int64_t subject_id = 0;
    try {
      subject_id = to.ensure_subject(subject);
    } catch (const std::exception& e) {
      throw std::runtime_error("store merge: " + where + ": " + e.what());
    }

    SessionRecord dst = src;
    dst.job_key = key;
    dst.subject_id = subject_id;
    if (const auto e = existing.find(key); e != existing.end()) {
      const SessionRecord& x = e->second;
      std::string diff;
      if (x.subject_id != subject_id) diff = "subject";
      else if (x.robot != dst.robot) diff = "robot";
      else if (x.controller != dst.controller) diff = "controller";
      else if (x.condition != dst.condition) diff = "condition";
      else if (x.seed != dst.seed) diff = "seed";
      else if (x.software_version != dst.software_version) diff = "software_version";
      else if (x.config_yaml != dst.config_yaml) diff = "configuration, " + first_line_difference(x.config_yaml, dst.config_yaml);
      if (!diff.empty()) throw std::runtime_error("store merge: " + where + " differ in the session's " + diff);
    } else {
      ++stats.sessions;
    }
    const std::int64_t session_id = to.ensure_session(dst);
    existing[key] = *to.session(session_id);

    // The gains this session stored last go with the trial after which they were stored.
    std::optional<ControllerState> state = from.controller_state(src.subject_id, src.robot, src.condition);
    if (state && state->session_id != src.id) state.reset();

    std::map<int, TrialRecord> have;
    for (auto& t : to.trials(session_id)) have.emplace(t.index, std::move(t));
    for (TrialRecord t : from.trials(src.id, o.signals)) {
      const auto h = have.find(t.index);
      if (h != have.end() && h->second.status == TrialStatus::kComplete) {
        if (t.status != TrialStatus::kComplete) continue;  // the complete one is kept
        const TrialRecord kept = o.signals ? *to.trial(h->second.id) : h->second;
        const std::string diff = trial_difference(kept, t, o.signals);
        if (!diff.empty()) {
          throw std::runtime_error("store merge: " + where + " both completed trial " + std::to_string(t.index) +
                                   " with a different " + diff);
        }
        ++stats.trials_identical;
        continue;
      }
      if (h != have.end() && t.status == TrialStatus::kAborted) continue;  // an aborted one is there
      t.session_id = session_id;
      ControllerState st;
      const bool with_state = state && state->trial_index == t.index && t.status == TrialStatus::kComplete;
      if (with_state) {
        st = *state;
        st.subject_id = 0;  // the session's subject in `to`
        st.session_id = 0;
      }
      to.commit_trial(t, with_state ? &st : nullptr);
      ++stats.trials;
    }
  }
  stats.subjects = static_cast<long>(to.subjects().size()) - subjects_before;
  return stats;
}

MergeStats merge_stores(const std::vector<std::string>& inputs, const std::string& out) {
  const auto t0 = std::chrono::steady_clock::now();
  if (inputs.size() < 2) throw std::invalid_argument("store merge: give at least two stores to merge");
  if (std::filesystem::exists(out)) {
    throw std::invalid_argument("store merge: --out " + out + " exists; give a new file (nothing was written)");
  }
  MergeStats stats;
  std::vector<std::unique_ptr<StudyStore>> stores;
  std::set<std::filesystem::path> seen;
  for (const std::string& path : inputs) {
    if (!std::filesystem::is_regular_file(path)) throw std::invalid_argument("store merge: " + path + ": no such study file");
    if (!seen.insert(std::filesystem::weakly_canonical(path)).second) {
      throw std::invalid_argument("store merge: " + path + " is given twice");
    }
    stats.bytes_in += static_cast<double>(std::filesystem::file_size(path));
    stores.push_back(std::make_unique<StudyStore>(path, OpenMode::kReadOnly));
  }
  // Every store against the first: equality is transitive, so this checks every pair.
  for (std::size_t i = 1; i < stores.size(); ++i) check_mergeable(*stores[0], *stores[i]);

  std::map<std::string, std::string> first_seen;
  const std::string partial = out + ".partial";
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(partial + ext);
  {
    const std::filesystem::path dir = std::filesystem::path(out).parent_path();
    if (!dir.empty()) std::filesystem::create_directories(dir);
    StudyStore merged(partial);
    merged.skip_sync();
    double wall = 0;
    std::string from;
    for (const auto& s : stores) {
      for (const auto& [key, value] : s->all_meta()) {
        if (key == "format" || key == "created_unix") continue;
        if (key == "wall_time_s") wall += std::atof(value.c_str());
        else if (!merged.meta(key)) merged.set_meta(key, value);
      }
      from += (from.empty() ? "" : " ") + s->path();
      CopyOptions o;
      o.first_seen = &first_seen;
      const CopyStats c = copy_sessions(*s, merged, o);
      for (const auto& session : s->sessions()) first_seen.emplace(session.job_key, s->path());
      stats.sessions += c.sessions;
      stats.trials += c.trials;
      stats.trials_identical += c.trials_identical;
    }
    merged.set_meta("wall_time_s", std::to_string(wall));
    merged.set_meta("merged_from", from);
  }
  for (const char* ext : {"-wal", "-shm", ""}) {
    if (std::filesystem::exists(partial + ext)) std::filesystem::rename(partial + ext, out + ext);
  }
  stats.stores = static_cast<int>(stores.size());
  stats.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

}  // namespace armrehab::store
