// export_csv on a small study built through StudyStore: trials.csv has a row per trial, and a
// trial's CSV reads back (strtod) to the stored samples bit for bit.
#include "armrehab/report/export.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <set>

#include "report_support.hpp"
#include "small_study.hpp"

namespace armrehab::report {
namespace {

using testing::parse_csv;
using testing::parse_double;
using testing::read_text;
using testing::TempDir;

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

struct Exported {
  TempDir dir;
  std::unique_ptr<store::StudyStore> db;
  ExportSummary summary;
  Exported() {
    db = std::make_unique<store::StudyStore>(dir / "study.db");
    testing::build_small_study(*db);
    summary = export_csv(*db, dir / "csv");
  }
};

TEST(ExportCsv, TrialsCsvHasARowPerTrialWithMetricsAndFiles) {
  Exported e;
  EXPECT_EQ(e.summary.trials, 21u);        // 4 sessions x 5 + one aborted
  EXPECT_EQ(e.summary.signal_files, 21u);  // 20 trials with signals, one of them with 2 rates
  const auto rows = parse_csv(read_text(e.dir / "csv/trials.csv"));
  ASSERT_EQ(rows.size(), 22u);
  const std::vector<std::string> header = {"session",    "subject",    "condition",   "index",
                                           "phase",      "status",     "t_start [s]", "t_end [s]",
                                           "peak_force", "rmse [rad]", "signals_csv"};
  EXPECT_EQ(rows[0], header);
  std::size_t aborted = 0;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    ASSERT_EQ(rows[r].size(), header.size()) << r;
    if (rows[r][5] == "aborted") {
      ++aborted;
      EXPECT_EQ(rows[r][0], "S1/EEB");
      EXPECT_EQ(rows[r][3], "6");
      EXPECT_EQ(rows[r][8], "");  // no peak_force in the aborted trial
      EXPECT_EQ(parse_double(rows[r][9]), 99.0);
      EXPECT_EQ(rows[r][10], "");
    }
  }
  EXPECT_EQ(aborted, 1u);
  // Row 1: S1/EEB trial 1, metrics to the last bit.
  EXPECT_EQ(rows[1][0], "S1/EEB");
  EXPECT_EQ(rows[1][1], "S1");
  EXPECT_EQ(rows[1][2], "EEB");
  EXPECT_EQ(rows[1][4], "baseline");
  EXPECT_EQ(bits(parse_double(rows[1][9])), bits(testing::metric("rmse", 0, 0, 1)));
  EXPECT_EQ(bits(parse_double(rows[1][8])), bits(testing::metric("peak_force", 0, 0, 1)));
  EXPECT_EQ(rows[1][10], "S1_EEB_trial001.csv");
}

TEST(ExportCsv, TrialCsvReadsBackToTheStoredSamplesBitForBit) {
  Exported e;
  for (const store::SessionRecord& s : e.db->sessions()) {
    for (const store::TrialRecord& t : e.db->trials(s.id, true)) {
      if (t.signals.empty()) continue;
      const bool two_rates = t.signals.size() == 3;
      // "S1/EEB", trial 3 -> csv/S1_EEB_trial003[_100Hz].csv
      std::string key = s.job_key;
      key[key.find('/')] = '_';
      char index[16];
      std::snprintf(index, sizeof index, "_trial%03d", t.index);
      const std::string base = e.dir / ("csv/" + key + index);
      const std::string file = base + (two_rates ? "_100Hz.csv" : ".csv");
      const auto rows = parse_csv(read_text(file));
      ASSERT_EQ(rows.size(), 38u) << file;  // header + 37 samples
      EXPECT_EQ(rows[0], (std::vector<std::string>{"t [s]", "q0 [rad]", "tau0 [N m]"}));
      for (std::size_t i = 0; i < 37; ++i) {
        ASSERT_EQ(rows[i + 1].size(), 3u);
        EXPECT_EQ(bits(parse_double(rows[i + 1][0])), bits(static_cast<double>(i) / 100.0));
        EXPECT_EQ(bits(parse_double(rows[i + 1][1])), bits(t.signals[0].samples[i])) << file << i;
        EXPECT_EQ(bits(parse_double(rows[i + 1][2])), bits(t.signals[1].samples[i])) << file << i;
      }
      if (two_rates) {
        const auto emg = parse_csv(read_text(base + "_1000Hz.csv"));
        ASSERT_EQ(emg.size(), 371u);
        EXPECT_EQ(emg[0], (std::vector<std::string>{"t [s]", "emg [mV]"}));
        for (std::size_t i = 0; i < 370; ++i) {
          EXPECT_EQ(bits(parse_double(emg[i + 1][1])), bits(t.signals[2].samples[i]));
        }
      }
    }
  }
  EXPECT_TRUE(std::filesystem::exists(e.dir / "csv/S2_free_trial003_100Hz.csv"));
  EXPECT_TRUE(std::filesystem::exists(e.dir / "csv/S2_free_trial003_1000Hz.csv"));
  EXPECT_FALSE(std::filesystem::exists(e.dir / "csv/S2_free_trial003.csv"));
}

TEST(ExportCsv, CollidingJobKeysGetTheSessionId) {
  TempDir dir;
  store::StudyStore db(dir / "study.db");
  const std::int64_t subject = db.ensure_subject({0, "S1", 70, 1.7, "{}"});
  for (const char* key : {"a/b", "a_b"}) {
    store::SessionRecord session;
    session.subject_id = subject;
    session.job_key = key;
    session.robot = "emu";
    session.controller = "aan";
    session.condition = "free";
    const std::int64_t id = db.ensure_session(session);
    store::TrialRecord t;
    t.session_id = id;
    t.index = 1;
    t.t_end = 1;
    t.signals.push_back({"q0", "", 10.0, {1.0, 2.0}});
    db.commit_trial(t);
  }
  export_csv(db, dir / "csv");
  std::set<std::string> files;
  for (const auto& p : std::filesystem::directory_iterator(dir / "csv")) {
    files.insert(p.path().filename().string());
  }
  EXPECT_EQ(files.size(), 3u);  // two trial files and trials.csv
  EXPECT_TRUE(files.count("a_b_trial001.csv"));
  EXPECT_TRUE(files.count("trials.csv"));
  // A channel without a unit has no brackets.
  EXPECT_EQ(parse_csv(read_text(dir / "csv/a_b_trial001.csv"))[0],
            (std::vector<std::string>{"t [s]", "q0"}));
}

}  // namespace
}  // namespace armrehab::report
