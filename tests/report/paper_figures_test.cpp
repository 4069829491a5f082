// The paper figures: multi-panel figures, the contour of a map, constant metrics as table rows,
// the registry of the studies' figures (Fig. 3 of seed 000 from a small store, its means by
// hand), report.json read back, and report compare marking a changed claim.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "armrehab/report/arm_support_maps.hpp"
#include "armrehab/report/compare.hpp"
#include "armrehab/report/figure.hpp"
#include "armrehab/report/study_report.hpp"
#include "report_support.hpp"
#include "small_study.hpp"

namespace armrehab::report {
namespace {

using testing::non_empty_file;
using testing::parse_csv;
using testing::parse_double;
using testing::read_text;
using testing::TempDir;

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

PanelFigure two_panels() {
  PanelFigure f;
  f.name = "two_panels";
  f.title = "Two panels";
  f.columns = 2;
  Panel a;
  a.title = "left";
  a.xlabel = "trial [#]";
  a.ylabel = "Kp [N m/rad]";
  a.series = {Series{"EEB", {1, 2, 3}, {3, 2, 1}, {0.1, 0.2, 0.1}, "lines", "", 0},
              Series{"JBJ", {1, 2, 3}, {1, 2, 3}, {}, "linespoints", "", 0}};
  a.shades = {{0.5, 2.5, "active"}};
  a.references = {{2.5, "paper: 2.5"}};
  Panel b;
  b.title = "right";
  b.xlabel = "metric [name]";
  b.ylabel = "change [%]";
  b.xtics = {"one", "two"};
  b.key = false;
  b.series = {Series{"EMU", {0.8, 1.8}, {-5, 10}, {}, "bars", "", 0}};
  f.panels = {a, b};
  return f;
}

TEST(RenderPanelFigure, WritesEveryFileWithEveryPanelsLabelsAndTheLegend) {
  TempDir dir;
  render_panel_figure(two_panels(), dir.str());
  for (const char* ext : {".png", ".svg", ".csv", ".gp"}) {
    EXPECT_TRUE(non_empty_file(dir / ("two_panels" + std::string(ext)))) << ext;
  }
  const std::string svg = read_text(dir / "two_panels.svg");
  for (const char* label : {"trial [#]", "Kp [N m/rad]", "metric [name]", "change [%]", "paper: 2.5", "active"}) {
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  }
  // The legend of the first panel names both series; the second panel has none.
  EXPECT_NE(svg.find(">EEB<"), std::string::npos);
  EXPECT_NE(svg.find(">JBJ<"), std::string::npos);
  EXPECT_EQ(svg.find(">EMU<"), std::string::npos);
  // One colour per condition: EEB's wherever it appears.
  const std::string gp = read_text(dir / "two_panels.gp");
  EXPECT_NE(gp.find(condition_colour("EEB")), std::string::npos);
  EXPECT_NE(gp.find("set multiplot layout 1,2"), std::string::npos);
  // The CSV holds every series of every panel, values as given.
  const auto rows = parse_csv(read_text(dir / "two_panels.csv"));
  ASSERT_EQ(rows.size(), 4u);
  ASSERT_EQ(rows[0].size(), 3u + 2u + 2u);
  EXPECT_EQ(rows[0][0], "left | EEB: trial [#]");
  EXPECT_EQ(rows[0][5], "right | EMU: metric [name]");
  EXPECT_EQ(parse_double(rows[2][6]), 10.0);
}

TEST(RenderPanelFigure, RejectsAPanelWithoutAxisLabels) {
  TempDir dir;
  PanelFigure f = two_panels();
  f.panels[1].ylabel.clear();
  EXPECT_THROW(render_panel_figure(f, dir.str()), std::invalid_argument);
}

TEST(Contour, LiesOnTheIsoLineOfALinearAndARadialField) {
  std::vector<double> x, y;
  for (int i = 0; i <= 40; ++i) x.push_back(-1 + 0.05 * i);
  y = x;
  std::vector<double> lin, rad;
  for (double yj : y) {
    for (double xi : x) {
      lin.push_back(2 * xi + 0.5 * yj);
      rad.push_back(std::hypot(xi, yj));
    }
  }
  // 2x + y/2 = 0.3 is a line; linear interpolation on a linear field is exact.
  const Series a = contour(x, y, lin, 0.3, "linear");
  ASSERT_GT(a.x.size(), 30u);
  for (std::size_t k = 0; k < a.x.size(); ++k) {
    if (std::isnan(a.y[k])) continue;
    EXPECT_NEAR(2 * a.x[k] + 0.5 * a.y[k], 0.3, 1e-12);
  }
  // r = 0.6: a circle, to the interpolation's error of a 0.05 cell.
  const Series b = contour(x, y, rad, 0.6, "radial");
  int points = 0;
  for (std::size_t k = 0; k < b.x.size(); ++k) {
    if (std::isnan(b.y[k])) continue;
    EXPECT_NEAR(std::hypot(b.x[k], b.y[k]), 0.6, 0.01);
    ++points;
  }
  EXPECT_GT(points, 40);
  // A level outside the range crosses nothing.
  EXPECT_TRUE(contour(x, y, rad, 5.0, "none").x.empty());
}

TEST(DefaultReport, AMetricConstantOverTheTrialsIsATableRowNotAPlot) {
  TempDir dir;
  store::StudyStore db(dir / "study.db");
  testing::build_small_study(db, true);
  const ReportPage page = default_report(db);
  for (const Figure& f : page.supplementary) {
    EXPECT_NE(f.name, "metric_beta1");
    EXPECT_NE(f.name, "metric_gamma");
  }
  EXPECT_EQ(page.supplementary.size(), 2u);
  std::map<std::string, std::string> rows;
  for (const ConstantMetric& c : page.constants) rows[c.metric + "/" + c.condition] = c.value;
  EXPECT_EQ(rows["beta1/EEB"], "0.01");
  EXPECT_EQ(rows["beta1/free"], "0.1");
  EXPECT_EQ(rows["gamma/"], "8");  // one row when every condition agrees
  write_report(page, dir / "report");
  const std::string html = read_text(dir / "report/index.html");
  EXPECT_NE(html.find("<details id=\"supplementary\">"), std::string::npos);
  EXPECT_NE(html.find("<td>beta1</td>"), std::string::npos);
}

// A store shaped like the AAN study: strategies EEB and JBJ, subjects S1 and S2, trials 1-6 in
// phases active (1-3), relaxed (4-5), new_coordination (6), Kp per joint and the errors.
double kp_of(int s, int c, int j, int k) { return 200 - 10 * k + 3 * s + 7 * c * j; }

// Subjects S1 and S2, each with one session per condition holding trials 1..trials; fill(t, s, c,
// k) sets trial k's phase and metrics for subject s and condition index c.
template <typename Fill>
void add_subject_sessions(store::StudyStore& db, const std::vector<std::string>& conditions, int trials, Fill fill) {
  for (int s = 0; s < 2; ++s) {
    store::SubjectRecord subject;
    subject.name = "S" + std::to_string(s + 1);
    subject.parameters_json = "{}";
    const std::int64_t sid = db.ensure_subject(subject);
    for (int c = 0; c < static_cast<int>(conditions.size()); ++c) {
      store::SessionRecord session;
      session.subject_id = sid;
      session.job_key = subject.name + "/" + conditions[c];
      session.condition = conditions[c];
      const std::int64_t id = db.ensure_session(session);
      for (int k = 1; k <= trials; ++k) {
        store::TrialRecord t;
        t.session_id = id;
        t.index = k;
        fill(t, s, c, k);
        db.commit_trial(t);
      }
    }
  }
}

void build_aan_like(store::StudyStore& db) {
  db.set_meta("study", "aan_comparison");
  db.set_meta("metric_unit.kp1", "N m/rad");
  add_subject_sessions(db, {"EEB", "JBJ"}, 6, [](store::TrialRecord& t, int s, int c, int k) {
    t.phase = k <= 3 ? "active" : k <= 5 ? "relaxed" : "new_coordination";
    for (int j = 1; j <= 4; ++j) t.metrics["kp" + std::to_string(j)] = kp_of(s, c, j, k);
    t.metrics["joint_error"] = 10 + k + s + c;
    t.metrics["ee_error"] = 1 + 0.1 * k;
  });
  db.replace_claims({{"aan.1", "Kp falls", "seed 000, Fig. 3", "EEB 170", true}});
}

TEST(StudyFigures, TheRegistryNamesEveryStudyWithPaperFigures) {
  std::map<std::string, bool> rows;
  for (const StudyFigures& r : study_figures()) rows[r.study] = r.add != nullptr;
  EXPECT_TRUE(rows["aan_comparison"]);
  EXPECT_TRUE(rows["transparency"]);
  EXPECT_TRUE(rows["arm_support"]);
}

TEST(StudyFigures, AanFig3IsKpPerJointMeanAndSeOverSubjectsWithThePhasesShaded) {
  TempDir dir;
  store::StudyStore db(dir / "aan.db");
  build_aan_like(db);
  const ReportPage page = study_report(db);
  ASSERT_GE(page.paper_figures.size(), 2u);
  const PanelFigure& f3 = page.paper_figures[0];
  EXPECT_EQ(f3.name, "fig3_kp");
  ASSERT_EQ(f3.panels.size(), 4u);
  for (int j = 1; j <= 4; ++j) {
    const Panel& p = f3.panels[j - 1];
    ASSERT_EQ(p.shades.size(), 3u);
    EXPECT_EQ(p.shades[1].label, "relaxed");
    EXPECT_EQ(p.shades[1].x0, 3.5);
    EXPECT_EQ(p.shades[1].x1, 5.5);
    ASSERT_GE(p.series.size(), 2u);
    for (int c = 0; c < 2; ++c) {
      const Series& s = p.series[c];
      EXPECT_EQ(s.label, c == 0 ? "EEB" : "JBJ");
      ASSERT_EQ(s.x.size(), 6u);
      for (int k = 1; k <= 6; ++k) {
        // Two subjects: mean (a + b) / 2, SE |a - b| / 2.
        const double a = kp_of(0, c, j, k), b = kp_of(1, c, j, k);
        EXPECT_NEAR(s.y[k - 1], (a + b) / 2, 1e-12);
        EXPECT_NEAR(s.se[k - 1], std::abs(a - b) / 2, 1e-12);
      }
    }
    // The paper's Kp0 = 200 is drawn.
    ASSERT_FALSE(p.references.empty());
    EXPECT_EQ(p.references[0].y, 200.0);
  }
  EXPECT_EQ(page.paper_figures[1].name, "fig4_errors");
  EXPECT_EQ(page.claim_notes.at("aan.1").figure, "fig3_kp");
  // The page links the claim to its figure.
  write_report(page, dir / "report");
  const std::string html = read_text(dir / "report/index.html");
  EXPECT_NE(html.find("href=\"#fig3_kp\""), std::string::npos);
  EXPECT_NE(html.find("<img src=\"fig3_kp.svg\""), std::string::npos);
}

// The slacking figure: an AAN-like store of 40 trials with the contribution of EEB and the
// FIXED_PD comparator, c = 1 - r_c (k - 1) + 0.01 s for subject s (r_EEB 0.001, r_PD 0.003).
double contribution_of(int s, int c, int k) { return 1 - (c == 0 ? 0.001 : 0.003) * (k - 1) + 0.01 * s; }

TEST(StudyFigures, AanSlackingFigureIsTheContributionOverTrialsAndItsChangePerCondition) {
  TempDir dir;
  store::StudyStore db(dir / "aan.db");
  db.set_meta("study", "aan_comparison");
  // Stored out of the report's order.
  add_subject_sessions(db, {"FIXED_PD", "EEB"}, 40, [](store::TrialRecord& t, int s, int c, int k) {
    t.phase = k >= 36 ? "new_coordination" : k >= 26 && k <= 30 ? "relaxed" : "active";
    t.metrics["contribution"] = contribution_of(s, c == 0 ? 1 : 0, k);
    t.metrics["kp1"] = 200;
  });
  const ReportPage page = study_report(db);
  const PanelFigure* f = nullptr;
  for (const PanelFigure& x : page.paper_figures) {
    if (x.name == "slacking_contribution") f = &x;
  }
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(f->panels.size(), 3u);
  const Panel& p = f->panels[0];
  ASSERT_EQ(p.series.size(), 2u);
  EXPECT_EQ(p.series[0].label, "EEB");  // the AAN strategies first, the comparator last and dashed
  EXPECT_EQ(p.series[1].label, "FIXED_PD");
  EXPECT_NE(p.series[1].dash, 0);
  for (int c = 0; c < 2; ++c) {
    ASSERT_EQ(p.series[c].x.size(), 40u);
    for (int k = 1; k <= 40; ++k) {
      // Two subjects 0.01 apart: mean + 0.005, SE 0.005.
      EXPECT_NEAR(p.series[c].y[k - 1], contribution_of(0, c, k) + 0.005, 1e-12);
      EXPECT_NEAR(p.series[c].se[k - 1], 0.005, 1e-12);
    }
  }
  // The middle panel: the same without the relaxed trials 26-30.
  const Panel& z = f->panels[1];
  ASSERT_EQ(z.series.size(), 2u);
  for (int k = 1; k <= 40; ++k) {
    if (k >= 26 && k <= 30) {
      EXPECT_TRUE(std::isnan(z.series[0].y[k - 1])) << k;
    } else {
      EXPECT_EQ(z.series[0].y[k - 1], p.series[0].y[k - 1]) << k;
    }
  }
  // Without a stored configuration the window ends at the last trial: trials 36-40 against 1-5,
  // a change of -35 r.
  const Panel& b = f->panels[2];
  ASSERT_EQ(b.series.size(), 2u);
  EXPECT_EQ(b.xtics, (std::vector<std::string>{"EEB", "FIXED_PD"}));
  EXPECT_NEAR(b.series[0].y[0], -35 * 0.001, 1e-12);
  EXPECT_NEAR(b.series[1].y[0], -35 * 0.003, 1e-12);
  EXPECT_EQ(page.claim_notes.at("aan.8").figure, "slacking_contribution");
  write_report(page, dir / "report");
  EXPECT_NE(read_text(dir / "report/index.html").find("<img src=\"slacking_contribution.svg\""), std::string::npos);
}

TEST(ReportJson, AReportFolderReadsBackAsTheStoreItCameFrom) {
  TempDir dir;
  store::StudyStore db(dir / "aan.db");
  build_aan_like(db);
  const ReportPage page = study_report(db);
  write_report(page, dir / "report");
  const report::Run run = load_run(dir / "report");
  ASSERT_EQ(run.pages.size(), 1u);
  const ReportPage& back = run.pages[0];
  EXPECT_EQ(back.study, "aan_comparison");
  ASSERT_EQ(back.claims.size(), 1u);
  EXPECT_EQ(back.claims[0].value, "EEB 170");
  EXPECT_EQ(back.claim_notes.at("aan.1").figure, "fig3_kp");
  ASSERT_EQ(back.paper_figures.size(), page.paper_figures.size());
  const Series& a = page.paper_figures[0].panels[2].series[1];
  const Series& b = back.paper_figures[0].panels[2].series[1];
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.label, b.label);
  ASSERT_EQ(back.headlines.size(), page.headlines.size());
}

TEST(ReportCompare, MarksAChangedClaimBetweenTwoStores) {
  TempDir dir;
  store::StudyStore a(dir / "a.db"), b(dir / "b.db");
  testing::build_small_study(a);
  testing::build_small_study(b);
  a.set_meta("study", "small");
  b.set_meta("study", "small");
  // B: small.2 now holds; small.1 keeps its verdict with another value.
  b.replace_claims({{"small.1", "rmse falls over the trials", "test, Fig. 1", "0.15 rad", true},
                    {"small.2", "EEB needs more force than free", "test, Fig. 2", "+1 N", true}});
  const ComparisonSummary s = write_comparison(load_run(dir / "a.db"), load_run(dir / "b.db"), dir / "cmp");
  EXPECT_EQ(s.studies_matched, 1u);
  EXPECT_EQ(s.claims_compared, 2u);
  EXPECT_EQ(s.claims_changed, 1u);
  EXPECT_EQ(s.values_changed, 1u);
  const std::string html = read_text(dir / "cmp/index.html");
  EXPECT_NE(html.find("<tr id=\"claim-small.2\" class=\"changed\">"), std::string::npos);
  EXPECT_NE(html.find("<tr id=\"claim-small.1\">"), std::string::npos);
  EXPECT_EQ(count(html, "&#9888; changed</b>"), 1u);
  EXPECT_NE(html.find("class=\"value changed\">0.15 rad"), std::string::npos);

  // A's report folder in place of its store: the same verdicts.
  write_report(study_report(a), dir / "a_report");
  const ComparisonSummary t = write_comparison(load_run(dir / "a_report"), load_run(dir / "b.db"), dir / "cmp2");
  EXPECT_EQ(t.claims_changed, 1u);
  EXPECT_EQ(t.studies_matched, 1u);
}

TEST(ReportCompare, OverlaysThePaperFiguresOfMatchingStudies) {
  TempDir dir;
  store::StudyStore a(dir / "a.db"), b(dir / "b.db");
  build_aan_like(a);
  build_aan_like(b);
  const ComparisonSummary s = write_comparison(load_run(dir / "a.db"), load_run(dir / "b.db"), dir / "cmp");
  EXPECT_EQ(s.claims_changed, 0u);
  EXPECT_GE(s.figures_overlaid, 2u);
  const std::string svg = read_text(dir / "cmp/compare_aan_comparison_fig3_kp.svg");
  EXPECT_NE(svg.find(">A: EEB<"), std::string::npos);
  EXPECT_NE(svg.find(">B: EEB<"), std::string::npos);
}

TEST(ReportCompare, RejectsAPathThatIsNeitherAStoreNorAReport) {
  TempDir dir;
  EXPECT_THROW(load_run(dir / "missing.db"), std::runtime_error);
  EXPECT_THROW(load_run(dir.str()), std::runtime_error);  // a folder without report.json
}

}  // namespace
}  // namespace armrehab::report
