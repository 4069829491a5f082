#include "armrehab/report/study_report.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace armrehab::report {
namespace {

const store::SignalRecord* channel(const store::TrialRecord& t, const std::string& name) {
  for (const auto& s : t.signals) {
    if (s.channel == name) return &s;
  }
  return nullptr;
}

std::vector<double> times(const store::SignalRecord& s) {
  std::vector<double> x(s.samples.size());
  for (size_t i = 0; i < x.size(); ++i) x[i] = static_cast<double>(i) / s.rate_hz;
  return x;
}

}  // namespace

std::vector<Figure> aan_trajectory_figures(const store::StudyStore& st, int first, int last) {
  // Sessions by subject and strategy.
  std::map<std::int64_t, std::map<std::string, std::int64_t>> by_subject;
  for (const auto& s : st.sessions()) by_subject[s.subject_id][s.condition] = s.id;
  // The typical subject: median of the mean joint error in the new-coordination trials.
  std::vector<std::pair<double, std::int64_t>> score;
  for (const auto& [subject, sessions] : by_subject) {
    double sum = 0;
    int n = 0;
    for (const auto& [strategy, sid] : sessions) {
      for (const auto& t : st.trials(sid)) {
        if (t.index >= first && t.index <= last && t.metrics.count("joint_error")) {
          sum += t.metrics.at("joint_error");
          ++n;
        }
      }
    }
    if (n > 0) score.emplace_back(sum / n, subject);
  }
  if (score.empty()) return {};
  std::sort(score.begin(), score.end());
  const std::int64_t typical = score[score.size() / 2].second;
  std::string subject_name = "subject " + std::to_string(typical);
  for (const auto& s : st.subjects()) {
    if (s.id == typical) subject_name = s.name;
  }

  std::vector<Figure> figs;
  const char* joints[4] = {"abduction", "flexion", "internal rotation", "elbow flexion"};
  for (const auto& [strategy, sid] : by_subject[typical]) {
    std::optional<store::TrialRecord> a, b;
    for (const auto& t : st.trials(sid)) {
      if (t.index == first) a = st.trial(t.id);
      if (t.index == last) b = st.trial(t.id);
    }
    if (!a || !b) continue;
    for (int j = 1; j <= 4; ++j) {
      const std::string q = "q" + std::to_string(j), qr = "q_r" + std::to_string(j);
      const auto* ref = channel(*a, qr);
      const auto* qa = channel(*a, q);
      const auto* qb = channel(*b, q);
      if (!ref || !qa || !qb) continue;
      Figure f;
      f.name = "fig5_" + sanitize_name(strategy) + "_q" + std::to_string(j);
      f.title = strategy + ", joint " + std::to_string(j) + " (" + joints[j - 1] + "), " + subject_name +
                ": trials " + std::to_string(first) + " and " + std::to_string(last);
      f.xlabel = "time in trial [s]";
      f.ylabel = std::string("q") + std::to_string(j) + " [deg]";
      auto deg = [](std::vector<double> v) {
        for (double& x : v) x *= 180.0 / 3.14159265358979323846;
        return v;
      };
      f.series.push_back({"reference", times(*ref), deg(ref->samples), {}, "lines"});
      f.series.push_back({"trial " + std::to_string(first), times(*qa), deg(qa->samples), {}, "lines"});
      f.series.push_back({"trial " + std::to_string(last), times(*qb), deg(qb->samples), {}, "lines"});
      figs.push_back(std::move(f));
    }
  }
  return figs;
}

ReportPage study_report(const store::StudyStore& st) {
  ReportPage page = default_report(st);
  if (st.meta("study").value_or("") == "aan_comparison") {
    for (auto& f : aan_trajectory_figures(st)) page.figures.push_back(std::move(f));
  }
  return page;
}

}  // namespace armrehab::report
