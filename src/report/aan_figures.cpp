// Seed 000's figures: Fig. 3 (Kp), Fig. 4 (errors), Fig. 5 (trajectories), and the gains, gamma
// and beta beside the paper's.
#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <unistd.h>

#include "armrehab/control/aan.hpp"
#include "armrehab/protocol/aan_study.hpp"
#include "armrehab/report/study_report.hpp"
#include "study_data.hpp"
#include "text.hpp"
#include "units.hpp"

namespace armrehab::report {
namespace {

using detail::fmt;

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
const char* const kJoints[4] = {"abduction", "flexion", "internal rotation", "elbow flexion"};
// The paper's values (seed 000, section III-C).
constexpr double kPaperKp0 = 200, kPaperKd0 = 6.6, kPaperKpMax = 300, kPaperKdMax = 10;
constexpr double kPaperGamma = 8, kPaperXi = 0.1;

// A metric's unit for an axis: the stored one without its explanation ("rad (sum over ...)" ->
// "rad"), else the fallback.
std::string unit_of(const store::StudyStore& st, const std::string& metric, const char* fallback) {
  std::string u = detail::metric_unit(st, metric).value_or(fallback);
  const auto paren = u.find(" (");
  return paren == std::string::npos ? u : u.substr(0, paren);
}

// The configuration the study ran with (the first session's), parsed by the protocol layer.
std::optional<protocol::AanStudy> study_config(const store::StudyStore& st) {
  const auto sessions = st.sessions();
  if (sessions.empty() || sessions.front().config_yaml.empty()) return std::nullopt;
  // load_aan_study reads a file: hand it the stored text through a private temporary file.
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  std::string path = (dir / "armrehab_aan_config_XXXXXX").string();
  const int fd = ::mkstemp(path.data());
  if (fd < 0) return std::nullopt;
  ::close(fd);
  std::optional<protocol::AanStudy> out;
  try {
    detail::write_file(path, sessions.front().config_yaml);
    out = protocol::load_aan_study(path);
  } catch (const std::exception&) {
    out = std::nullopt;  // an older or foreign configuration: the page goes without it
  }
  std::error_code ec;
  std::filesystem::remove(path, ec);
  return out;
}

// Fig. 3: one panel per joint, Kp over the trials per strategy.
PanelFigure fig3(const store::StudyStore& st, const std::vector<std::string>& strategies,
                 const std::vector<Shade>& phases) {
  PanelFigure f;
  f.name = "fig3_kp";
  f.title = "Fig. 3: Kp per joint over the trials, mean \xC2\xB1 SE over subjects";
  f.caption =
      "As seed 000's Fig. 3: the gain used in each trial, per strategy; shaded, the phases "
      "(active, relaxed, active, new coordination; gains zeroed after trial 35). Dotted: the "
      "paper's initial Kp = 200 N m/rad and its decay alone (\"paper: decay\"), 200 - 8 (k - 1) N m/rad.";
  f.columns = 2;
  for (int j = 1; j <= 4; ++j) {
    Panel p;
    p.title = "joint " + std::to_string(j) + " (" + kJoints[j - 1] + ")";
    p.xlabel = "trial [#]";
    p.ylabel = "Kp" + std::to_string(j) + " [" + unit_of(st, "kp" + std::to_string(j), "N m/rad") + "]";
    p.shades = phases;
    p.key = j == 1;
    const auto by = detail::metric_by_trial(st, "kp" + std::to_string(j));
    for (const std::string& s : strategies) {
      if (by.count(s)) p.series.push_back(detail::mean_se_series(s, by.at(s)));
    }
    // The paper's gamma alone from its Kp0: the decay with a zero error.
    Series decay;
    decay.label = "paper: decay";
    decay.colour = "#555555";
    decay.dash = 3;
    int last = 1;
    for (const Series& s : p.series) {
      for (double x : s.x) last = std::max(last, int(x));
    }
    for (int k = 1; k <= std::min(26, last); ++k) {
      decay.x.push_back(k);
      decay.y.push_back(kPaperKp0 - kPaperGamma * (k - 1));
    }
    if (p.series.empty()) continue;
    p.series.push_back(decay);
    p.references.push_back({kPaperKp0, "paper: Kp0 = 200"});
    f.panels.push_back(std::move(p));
  }
  return f;
}

// Fig. 4: joint and end-effector error over the trials (top) and per phase (bottom).
PanelFigure fig4(const store::StudyStore& st, const std::vector<std::string>& strategies,
                 const std::vector<Shade>& phases) {
  PanelFigure f;
  f.name = "fig4_errors";
  f.title = "Fig. 4: joint and end-effector error, mean \xC2\xB1 SE over subjects";
  f.caption =
      "As seed 000's Fig. 4 (each error the sum of its position and velocity terms over the "
      "trial): over the trials with the phases shaded, and the mean of each phase.";
  f.columns = 2;
  const std::pair<const char*, const char*> metrics[] = {{"joint_error", "joint error"},
                                                         {"ee_error", "end-effector error"}};
  std::vector<Panel> bars;
  for (const auto& [metric, label] : metrics) {
    const std::string unit = unit_of(st, metric, "1");
    Panel p;
    p.title = std::string(label) + " per trial";
    p.xlabel = "trial [#]";
    p.ylabel = std::string(label) + " [" + unit + "]";
    p.shades = phases;
    p.key = std::string(metric) == "joint_error";
    const auto by = detail::metric_by_trial(st, metric);
    for (const std::string& s : strategies) {
      if (by.count(s)) p.series.push_back(detail::mean_se_series(s, by.at(s)));
    }
    // Per phase: the mean over the phase's trials and the subjects, bars side by side.
    Panel b;
    b.title = std::string(label) + " per phase";
    b.xlabel = "phase [trials]";
    b.ylabel = p.ylabel;
    b.key = false;
    for (const Shade& ph : phases) {
      b.xtics.push_back((ph.label == "new coordination" ? std::string("new coord.") : ph.label) + " " +
                        std::to_string(int(ph.x0 + 0.5)) + "-" + std::to_string(int(ph.x1 - 0.5)));
    }
    for (std::size_t k = 0; k < strategies.size(); ++k) {
      if (!by.count(strategies[k]) || phases.empty()) continue;
      Series s;
      s.label = strategies[k];
      s.style = "bars";
      const double offset = (double(k) - 0.5 * double(strategies.size() - 1)) * 0.34 *
                            (strategies.size() > 3 ? 3.0 / double(strategies.size()) : 1.0);
      for (std::size_t q = 0; q < phases.size(); ++q) {
        double sum = 0;
        int n = 0;
        for (const auto& [index, m] : by.at(strategies[k])) {
          if (index > phases[q].x0 && index < phases[q].x1 && std::isfinite(m.mean)) {
            sum += m.mean;
            ++n;
          }
        }
        s.x.push_back(double(q + 1) + offset);
        s.y.push_back(n ? sum / n : NAN);
      }
      b.series.push_back(std::move(s));
    }
    if (!p.series.empty()) f.panels.push_back(std::move(p));
    if (!b.series.empty()) bars.push_back(std::move(b));
  }
  for (Panel& b : bars) f.panels.push_back(std::move(b));
  return f;
}

// Fig. 5: rows JBJ, EEB, SJB (the paper's order), columns the joints; trials first and last of
// the new coordination against the reference, for the typical subject.
std::optional<PanelFigure> fig5(const store::StudyStore& st, int first, int last) {
  std::map<std::int64_t, std::map<std::string, std::int64_t>> by_subject;
  for (const auto& s : st.sessions()) by_subject[s.subject_id][s.condition] = s.id;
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
  if (score.empty()) return std::nullopt;
  std::sort(score.begin(), score.end());
  const std::int64_t typical = score[score.size() / 2].second;
  std::string subject_name = "subject " + std::to_string(typical);
  for (const auto& s : st.subjects()) {
    if (s.id == typical) subject_name = s.name;
  }

  PanelFigure f;
  f.name = "fig5_trajectories";
  f.title = "Fig. 5: joint trajectories of " + subject_name + ", trials " + std::to_string(first) +
            " (dashed) and " + std::to_string(last) + " (solid) against the reference (grey)";
  f.caption =
      "As seed 000's Fig. 5: one row per strategy (JBJ, EEB, SJB), one column per joint; the "
      "typical subject is the one with the median joint error over trials " +
      std::to_string(first) + "-" + std::to_string(last) + ".";
  f.columns = 4;
  f.panel_width = 420;
  f.panel_height = 300;
  for (const std::string& strategy :
       detail::ordered_conditions(st, {"JBJ", "EEB", "SJB", "SJB_PJ", "BLEND"})) {
    if (strategy == protocol::kFixedPd) continue;  // not a strategy of the paper's figure
    const auto sid = by_subject[typical].find(strategy);
    if (sid == by_subject[typical].end()) continue;
    std::optional<store::TrialRecord> a, b;
    for (const auto& t : st.trials(sid->second)) {
      if (t.index == first) a = st.trial(t.id);
      if (t.index == last) b = st.trial(t.id);
    }
    if (!a || !b) continue;
    for (int j = 1; j <= 4; ++j) {
      const std::string q = "q" + std::to_string(j), qr = "q_r" + std::to_string(j);
      const auto* ref = detail::channel(*a, qr);
      const auto* qa = detail::channel(*a, q);
      const auto* qb = detail::channel(*b, q);
      if (!ref || !qa || !qb) continue;
      auto deg = [](std::vector<double> v) {
        for (double& x : v) x *= kRadToDeg;
        return v;
      };
      Panel p;
      p.title = strategy + ", joint " + std::to_string(j) + " (" + kJoints[j - 1] + ")";
      p.xlabel = "time in trial [s]";
      p.ylabel = "q" + std::to_string(j) + " [deg]";
      p.key = f.panels.empty();
      const std::string colour = condition_colour(strategy);
      Series r{"reference", detail::times(*ref), deg(ref->samples), {}, "lines", "#888888", 1};
      Series s36{"trial " + std::to_string(first), detail::times(*qa), deg(qa->samples), {}, "lines", colour, 2};
      Series s40{"trial " + std::to_string(last), detail::times(*qb), deg(qb->samples), {}, "lines", colour, 1};
      for (Series* s : {&r, &s36, &s40}) {
        detail::decimate(*s, 400);
        p.series.push_back(std::move(*s));
      }
      f.panels.push_back(std::move(p));
    }
  }
  if (f.panels.empty()) return std::nullopt;
  return f;
}

// The slacking figure (issue 12, not in seed 000): the subject's own contribution over the trials
// per strategy and the FIXED_PD comparator, and its change from the first to the last 5 trials.
std::optional<PanelFigure> fig_slacking(const store::StudyStore& st, const std::vector<std::string>& strategies,
                                        const std::vector<Shade>& phases, int window_end) {
  const auto by = detail::metric_by_trial(st, "contribution");
  if (by.empty()) return std::nullopt;
  PanelFigure f;
  f.name = "slacking_contribution";
  f.title = "Slacking: the subject's own contribution over the trials, mean \xC2\xB1 SE over subjects";
  f.caption =
      "Not a figure of seed 000 (issue 12, after Emken et al. 2007): the RMS of the subject's feed-forward torque "
      "over the RMS of the gravity torque of their arm (1: they carry their arm; 0.2 x in the relaxed trials, "
      "by their effort), per AAN strategy and the comparator FIXED_PD (the same Kp in every trial); right: "
      "the same without the relaxed trials, to scale; below: the mean of the 5 trials before the gain reset "
      "(to trial " + std::to_string(window_end) + ") minus that of trials 1-5 (claim aan.8).";
  f.columns = 2;
  Panel p;
  p.title = "contribution per trial";
  p.xlabel = "trial [#]";
  p.ylabel = "contribution [1]";
  p.shades = phases;
  Panel zoom;
  zoom.title = "contribution, active trials";
  zoom.xlabel = p.xlabel;
  zoom.ylabel = p.ylabel;
  zoom.shades = phases;
  zoom.key = false;
  Panel b;
  const int n = std::min(5, window_end / 2);
  b.title = "change, trials " + std::to_string(window_end - n + 1) + "-" + std::to_string(window_end) + " - trials 1-" +
            std::to_string(n);
  b.xlabel = "condition [name]";
  b.ylabel = "change of contribution [1]";
  b.key = false;
  for (const std::string& s : strategies) {
    const auto it = by.find(s);
    if (it == by.end() || it->second.empty()) continue;
    Series line = detail::mean_se_series(s, it->second);
    if (s == protocol::kFixedPd) line.dash = 2;
    // Without the relaxed trials (their effort of 0.2 sets the scale of the first panel).
    Series active = line;
    for (std::size_t i = 0; i < active.x.size(); ++i) {
      for (const Shade& ph : phases) {
        if (ph.label == "relaxed" && active.x[i] > ph.x0 && active.x[i] < ph.x1) {
          active.y[i] = NAN;
          if (i < active.se.size()) active.se[i] = NAN;
        }
      }
    }
    p.series.push_back(std::move(line));
    zoom.series.push_back(std::move(active));
    // Means over the two windows of the per-trial means.
    double a = 0, z = 0;
    int na = 0, nz = 0;
    for (const auto& [k, m] : it->second) {
      if (!std::isfinite(m.mean)) continue;
      if (k <= n) a += m.mean, ++na;
      if (k > window_end - n && k <= window_end) z += m.mean, ++nz;
    }
    Series bar;
    bar.label = s;
    bar.style = "bars";
    b.xtics.push_back(s);
    bar.x.push_back(double(b.xtics.size()));
    bar.y.push_back(na && nz ? z / nz - a / na : NAN);
    b.series.push_back(std::move(bar));
  }
  if (p.series.empty()) return std::nullopt;
  p.references.push_back({1.0, "carries the arm"});
  f.panels.push_back(std::move(p));
  f.panels.push_back(std::move(zoom));
  f.panels.push_back(std::move(b));
  return f;
}

// The mean over subjects and joints of Kp in trial k for a strategy (NaN if absent).
double mean_kp(const std::map<std::string, std::map<int, analysis::MeanSe>> by_joint[4],
               const std::string& strategy, int k) {
  double sum = 0;
  int n = 0;
  for (int j = 0; j < 4; ++j) {
    const auto s = by_joint[j].find(strategy);
    if (s == by_joint[j].end()) continue;
    const auto t = s->second.find(k);
    if (t == s->second.end() || !std::isfinite(t->second.mean)) continue;
    sum += t->second.mean;
    ++n;
  }
  return n ? sum / n : NAN;
}

}  // namespace

void add_aan_figures(const store::StudyStore& st, ReportPage& page) {
  // A readable title unless the study names itself (meta key "name").
  if (!st.meta("name")) page.title = "Assist-as-needed: three error signals on the ABLE (seed 000)";
  const std::vector<std::string> strategies =
      detail::ordered_conditions(st, {"EEB", "JBJ", "SJB", "SJB_PJ", "BLEND", protocol::kFixedPd});
  const std::vector<Shade> phases = detail::phase_shades(st);
  PanelFigure f3 = fig3(st, strategies, phases);
  if (!f3.panels.empty()) page.paper_figures.push_back(std::move(f3));
  PanelFigure f4 = fig4(st, strategies, phases);
  if (!f4.panels.empty()) page.paper_figures.push_back(std::move(f4));
  int last = 0;
  for (const Shade& s : phases) last = std::max(last, int(s.x1 - 0.5));
  const int first = phases.empty() ? 36 : int(phases.back().x0 + 0.5);
  if (auto f5 = fig5(st, first, last > 0 ? last : 40)) page.paper_figures.push_back(std::move(*f5));
  const std::optional<protocol::AanStudy> cfg = study_config(st);
  const int window_end = cfg ? protocol::slacking_window_end(*cfg) : (last > 0 ? last : 40);
  if (auto fs = fig_slacking(st, strategies, phases, window_end)) page.paper_figures.push_back(std::move(*fs));

  // Claims: the paper's finding and the figure it shows.
  page.claim_notes["aan.1"] = {"Kp falls from 200 towards transparency within 25 trials (gamma = 8 per trial)", "fig3_kp"};
  page.claim_notes["aan.2"] = {"Kp rises while the subject relaxes", "fig3_kp"};
  page.claim_notes["aan.3"] = {"Kp falls once the subject is active again", "fig3_kp"};
  page.claim_notes["aan.4"] = {"JBJ: four joints adapt differently; EEB, SJB: one gain for all joints", "fig3_kp"};
  page.claim_notes["aan.5"] = {"trials 36-40: EEB gains remain almost null; JBJ assists most", "fig3_kp"};
  page.claim_notes["aan.6"] = {"trials 36-40: small end-effector error for all; large joint error for EEB", "fig4_errors"};
  page.claim_notes["aan.7"] = {"Kd = 6.6 N m s/rad at Kp = 200 N m/rad", ""};
  page.claim_notes["aan.8"] = {"not in seed 000: assist-as-needed counters slacking (Emken et al. 2007; issue 12)",
                               "slacking_contribution"};

  // Headline numbers for report compare.
  std::map<std::string, std::map<int, analysis::MeanSe>> by_joint[4];
  for (int j = 0; j < 4; ++j) by_joint[j] = detail::metric_by_trial(st, "kp" + std::to_string(j + 1));
  const int end_active = phases.empty() ? 25 : int(phases.front().x1 - 0.5);
  for (const std::string& s : strategies) {
    page.headlines.push_back({"mean Kp in trial " + std::to_string(end_active) + ", " + s,
                              mean_kp(by_joint, s, end_active), "N m/rad", "towards 0 (Fig. 3)"});
  }
  for (const std::string& s : strategies) {
    page.headlines.push_back({"mean Kp in trial " + std::to_string(last > 0 ? last : 40) + ", " + s,
                              mean_kp(by_joint, s, last > 0 ? last : 40), "N m/rad",
                              s == "EEB" ? "almost 0 (Fig. 3)" : ""});
  }
  // Per strategy, a metric's per-trial means averaged over the trials lo..hi, as headlines.
  auto trial_mean_headlines = [&](const char* metric, int lo, int hi, const std::string& window, const std::string& unit) {
    const auto by = detail::metric_by_trial(st, metric);
    for (const std::string& s : strategies) {
      if (!by.count(s)) continue;
      double sum = 0;
      int n = 0;
      for (const auto& [k, m] : by.at(s)) {
        if (k >= lo && k <= hi && std::isfinite(m.mean)) {
          sum += m.mean;
          ++n;
        }
      }
      page.headlines.push_back({std::string(metric) + " in trials " + window + ", " + s, n ? sum / n : NAN, unit, ""});
    }
  };
  for (const char* metric : {"joint_error", "ee_error"}) {
    trial_mean_headlines(metric, first, std::numeric_limits<int>::max(), std::to_string(first) + "+",
                         unit_of(st, metric, ""));
  }

  // The cuff forces while the gains adapt (the cohort table's window, issue 13): trials 1 to the
  // end of the first active phase. Stores written before the RMS was recorded have none.
  for (const char* metric : {"rms_cuff_force", "peak_cuff_force"}) {
    trial_mean_headlines(metric, 1, end_active, "1-" + std::to_string(end_active), "N");
  }

  // The subject's contribution at the last trial (claim aan.8).
  {
    const auto by = detail::metric_by_trial(st, "contribution");
    const int k_last = last > 0 ? last : 40;
    for (const std::string& s : strategies) {
      if (!by.count(s) || !by.at(s).count(k_last)) continue;
      page.headlines.push_back({"contribution in trial " + std::to_string(k_last) + ", " + s, by.at(s).at(k_last).mean,
                                "1", s == protocol::kFixedPd ? "falls (slacking)" : "falls less than FIXED_PD's"});
    }
  }

  // The gains, gamma and beta beside the paper's (seed 000, section III-C).
  if (cfg) {
    const human::AdaptationParams& a = cfg->adaptation;
    page.parameters.push_back({"subject adaptation (issue 12)", "", human::to_string(a.model),
                               "not in seed 000; Smith et al. 2006 rates"});
    if (a.model == human::AdaptationModel::kTwoState) {
      page.parameters.push_back({"A_f, B_f, A_s, B_s", "", fmt("%g", a.a_fast) + ", " + fmt("%g", a.b_fast) + ", " +
                                 fmt("%g", a.a_slow) + ", " + fmt("%g", a.b_slow), "Smith et al. 2006: 0.92, 0.03, 0.996, 0.004"});
    } else if (a.model == human::AdaptationModel::kOneState) {
      page.parameters.push_back({"A, B", "", fmt("%g", a.a_single) + ", " + fmt("%g", a.b_single), "Smith et al. 2006: 0.99, 0.013"});
    }
    if (std::find(cfg->strategies.begin(), cfg->strategies.end(), protocol::kFixedPd) != cfg->strategies.end()) {
      page.parameters.push_back({"FIXED_PD: Kp [N m/rad], subjects", "", fmt("%g", cfg->fixed_pd_kp) + ", " +
                                 std::to_string(cfg->fixed_pd_subjects), "the comparator of issue 12: Kp = 200"});
    }
    const control::AanParams& g = cfg->gains;
    page.parameters.push_back({"initial Kp [N m/rad]", "", fmt("%g", g.kp_init), fmt("%g", kPaperKp0)});
    page.parameters.push_back({"initial Kd [N m s/rad]", "", fmt("%.4g", control::kd_of_kp(g, g.kp_init)),
                               fmt("%g", kPaperKd0)});
    page.parameters.push_back({"Kp range [N m/rad]", "", fmt("%g", g.kp_min) + " - " + fmt("%g", g.kp_max),
                               "0 - " + fmt("%g", kPaperKpMax)});
    page.parameters.push_back({"Kd range [N m s/rad]", "", fmt("%g", g.kd_min) + " - " + fmt("%g", g.kd_max),
                               "0 - " + fmt("%g", kPaperKdMax)});
    std::string gamma;
    for (int i = 0; i < g.gamma.size(); ++i) gamma += (i ? ", " : "") + fmt("%g", g.gamma[i]);
    page.parameters.push_back({"gamma, decay per trial [N m/rad]", "", gamma, fmt("%g", kPaperGamma) + " for every joint"});
    page.parameters.push_back({"xi, velocity weight [s]", "", fmt("%g", g.xi), fmt("%g", kPaperXi)});
    page.parameters.push_back({"beta rule", "", cfg->beta_rule,
                               "from the robot's error range alone, rigid against transparent"});
  }
  // beta per strategy: ours (stored per trial, constant) against the paper's.
  for (const std::string& s : strategies) {
    std::string ours;
    for (int j = 1; j <= 4; ++j) {
      const auto by = detail::metric_by_trial(st, "beta" + std::to_string(j));
      if (!by.count(s) || by.at(s).empty()) continue;
      ours += (ours.empty() ? "" : ", ") + fmt("%.3g", by.at(s).begin()->second.mean);
    }
    if (ours.empty()) continue;
    std::string paper;
    try {
      const VecN b = protocol::paper_beta(control::aan_strategy_from_string(s));
      for (int i = 0; i < b.size(); ++i) paper += (i ? ", " : "") + fmt("%g", b[i]);
    } catch (const std::exception&) {
      paper = "";
    }
    page.parameters.push_back({"beta per joint [" + unit_of(st, "beta1", "N m/rad per unit of z") + "]", s,
                               ours, paper + (s == "SJB_PJ" || s == "BLEND" ? " (an extension; not in the paper)" : "")});
  }
  // The constant beta rows of the supplement get the paper's values too.
  for (ConstantMetric& c : page.constants) {
    if (c.metric.rfind("beta", 0) != 0 || c.metric.size() != 5 || c.condition.empty()) continue;
    try {
      const VecN b = protocol::paper_beta(control::aan_strategy_from_string(c.condition));
      const int j = c.metric[4] - '1';
      if (j >= 0 && j < b.size()) c.paper = fmt("%g", b[j]);
    } catch (const std::exception&) {
    }
  }
}

}  // namespace armrehab::report
