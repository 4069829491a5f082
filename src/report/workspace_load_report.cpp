#include "armrehab/report/workspace_load_report.hpp"

#include <cmath>
#include <map>
#include <string>

#include "armrehab/protocol/patients.hpp"
#include "armrehab/report/study_report.hpp"

namespace armrehab::report {

std::vector<protocol::FarthestPoint> workspace_load_points(const store::StudyStore& st) {
  std::vector<protocol::FarthestPoint> out;
  store::for_each_complete_trial(st, [&](const std::string& subject, const store::SessionRecord&,
                                         const store::TrialRecord& t) {
    if (!t.metrics.count("far_x") || !t.metrics.count("support")) return;
    out.push_back({subject, t.metrics.at("support"), static_cast<int>(t.metrics.at("direction")), t.metrics.at("far_x"),
                   t.metrics.at("far_y")});
  });
  return out;
}

std::vector<Figure> workspace_load_figures(const store::StudyStore& st) {
  const std::vector<protocol::FarthestPoint> points = workspace_load_points(st);
  int directions = 0;
  for (const auto& p : points) directions = std::max(directions, p.direction + 1);
  std::vector<Figure> figs;
  if (directions < 3) return figs;
  // Area against support, one series per cohort.
  Figure area{"work_area_vs_support", "Work area against arm-weight support", "support [%]", "work area [cm^2]", {}};
  for (const std::string& cohort : protocol::patient_bands()) {
    Series s;
    s.label = cohort;
    s.style = "linespoints";
    for (const auto& a : protocol::work_areas(points, directions)) {
      if (a.cohort != cohort) continue;
      s.x.push_back(100 * a.support);
      s.y.push_back(a.mean_cm2);
      s.se.push_back(a.se_cm2);
    }
    if (!s.x.empty()) area.series.push_back(std::move(s));
  }
  if (area.series.empty()) return figs;
  figs.push_back(std::move(area));
  // One subject's polygons at the highest and the lowest support: the most impaired cohort's first.
  const auto areas = protocol::subject_areas(points, directions);
  std::string shown;
  for (const std::string& cohort : protocol::patient_bands()) {
    for (const auto& [subject, levels] : areas) {
      if (protocol::cohort_of(subject) == cohort && levels.size() >= 2 && (shown.empty() || protocol::cohort_of(shown) != cohort)) {
        shown = subject;
        break;
      }
    }
  }
  if (shown.empty()) return figs;
  const auto& levels = areas.at(shown);
  const double hi = levels.rbegin()->first, lo = levels.begin()->first;
  Figure poly{"reach_polygons", "Farthest points reached by " + shown, "x forward [cm]", "y left [cm]", {}};
  for (double level : {hi, lo}) {
    std::map<int, std::pair<double, double>> dirs;
    for (const auto& p : points)
      if (p.subject == shown && p.support == level) dirs[p.direction] = {p.x, p.y};
    Series s;
    s.label = "support " + std::to_string(static_cast<int>(std::lround(100 * level))) + " %";
    s.style = "linespoints";
    for (const auto& [k, xy] : dirs) {
      s.x.push_back(100 * xy.first);
      s.y.push_back(100 * xy.second);
    }
    if (!dirs.empty()) {  // closed
      s.x.push_back(100 * dirs.begin()->second.first);
      s.y.push_back(100 * dirs.begin()->second.second);
    }
    poly.series.push_back(std::move(s));
  }
  figs.push_back(std::move(poly));
  return figs;
}

void add_workspace_load_figures(const store::StudyStore& st, ReportPage& page) {
  if (!st.meta("name")) page.title = "Work area against abduction loading in virtual stroke patients (Sukal, Ellis & Dewald 2007)";
  for (auto& f : workspace_load_figures(st)) page.figures.push_back(std::move(f));
}

}  // namespace armrehab::report
