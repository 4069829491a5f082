#include "armrehab/report/export.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <vector>

#include "armrehab/report/figure.hpp"
#include "text.hpp"
#include "units.hpp"

namespace armrehab::report {
namespace {

namespace fs = std::filesystem;
using detail::csv_field;
using detail::format_number;

// Channels that share a rate, with the file they go to.
struct RateGroup {
  double rate_hz = 0;
  std::vector<const store::SignalRecord*> channels;
};

std::vector<RateGroup> rate_groups(const store::TrialRecord& t) {
  std::vector<RateGroup> groups;
  for (const store::SignalRecord& s : t.signals) {
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const RateGroup& g) { return g.rate_hz == s.rate_hz; });
    if (it == groups.end()) {
      groups.push_back({s.rate_hz, {}});
      it = groups.end() - 1;
    }
    it->channels.push_back(&s);
  }
  return groups;
}

// Header "t [s],ch [unit],..." then row i: i / rate, then each channel's sample i (or empty).
std::string signal_csv(const RateGroup& g, const std::string& file) {
  if (!(g.rate_hz > 0)) {
    throw std::runtime_error(file + ": channel '" + g.channels.front()->channel + "' has rate " +
                             format_number(g.rate_hz) + " Hz; a positive rate is needed for t");
  }
  std::string out = "t [s]";
  std::size_t rows = 0;
  for (const store::SignalRecord* s : g.channels) {
    out += ',' + csv_field(s->unit.empty() ? s->channel : s->channel + " [" + s->unit + "]");
    rows = std::max(rows, s->samples.size());
  }
  out += '\n';
  for (std::size_t i = 0; i < rows; ++i) {
    out += format_number(static_cast<double>(i) / g.rate_hz);
    for (const store::SignalRecord* s : g.channels) {
      out += ',';
      if (i < s->samples.size()) out += format_number(s->samples[i]);
    }
    out += '\n';
  }
  return out;
}

const char* status_text(store::TrialStatus s) {
  return s == store::TrialStatus::kComplete ? "complete" : "aborted";
}

}  // namespace

ExportSummary export_csv(const store::StudyStore& store, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create directory " + dir + ": " + ec.message());

  std::map<std::int64_t, std::string> subject_names;
  for (const store::SubjectRecord& s : store.subjects()) subject_names[s.id] = s.name;
  const std::vector<store::SessionRecord> sessions = store.sessions();

  // File stems from the job keys; a key that collides after sanitizing gets _s<id>.
  std::map<std::int64_t, std::string> stems;
  std::set<std::string> taken;
  for (const store::SessionRecord& s : sessions) {
    std::string stem = sanitize_name(s.job_key);
    if (!taken.insert(stem).second) {
      stem += "_s" + std::to_string(s.id);
      taken.insert(stem);
    }
    stems[s.id] = stem;
  }

  ExportSummary summary;
  std::set<std::string> metric_names;
  struct Row {
    const store::SessionRecord* session;
    store::TrialRecord trial;  // without signals and events
    std::string files;
  };
  std::vector<Row> rows;
  for (const store::SessionRecord& s : sessions) {
    // Signals one trial at a time, so memory stays that of one trial.
    for (store::TrialRecord& row : store.trials(s.id)) {
      std::optional<store::TrialRecord> loaded = store.trial(row.id);
      if (!loaded) {
        throw std::runtime_error("trial " + std::to_string(row.id) + " vanished during export");
      }
      store::TrialRecord& t = *loaded;
      char index[32];
      std::snprintf(index, sizeof index, "_trial%03d", t.index);
      const std::string stem = stems[s.id] + index;
      // One file per rate group: the plain name when the trial has a single rate.
      const std::vector<RateGroup> groups = rate_groups(t);
      std::string files;
      for (const RateGroup& g : groups) {
        const std::string file =
            groups.size() == 1
                ? stem + ".csv"
                : sanitize_name(stem + "_" + format_number(g.rate_hz) + "Hz") + ".csv";
        detail::write_file((fs::path(dir) / file).string(), signal_csv(g, file));
        files += (files.empty() ? "" : ";") + file;
        ++summary.signal_files;
      }
      for (const auto& [name, value] : t.metrics) metric_names.insert(name);
      t.signals.clear();
      t.events.clear();
      rows.push_back({&s, std::move(t), std::move(files)});
    }
  }

  // trials.csv: fixed columns, one per metric, then the signal files.
  std::string out = "session,subject,condition,index,phase,status,t_start [s],t_end [s]";
  for (const std::string& m : metric_names) {
    const auto unit = detail::metric_unit(store, m);
    out += ',' + csv_field(unit ? m + " [" + *unit + "]" : m);
  }
  out += ",signals_csv\n";
  for (const Row& r : rows) {
    const auto subject = subject_names.find(r.session->subject_id);
    out += csv_field(r.session->job_key) + ',' +
           csv_field(subject == subject_names.end() ? "" : subject->second) + ',' +
           csv_field(r.trial.condition.empty() ? r.session->condition : r.trial.condition) + ',' +
           std::to_string(r.trial.index) + ',' + csv_field(r.trial.phase) + ',' +
           status_text(r.trial.status) + ',' + format_number(r.trial.t_start) + ',' +
           format_number(r.trial.t_end);
    for (const std::string& m : metric_names) {
      out += ',';
      const auto it = r.trial.metrics.find(m);
      if (it != r.trial.metrics.end()) out += format_number(it->second);
    }
    out += ',' + csv_field(r.files) + '\n';
  }
  detail::write_file((fs::path(dir) / "trials.csv").string(), out);
  summary.trials = rows.size();
  return summary;
}

}  // namespace armrehab::report
