// A study store is resumed only with the hardware its sessions ran on (store::StudyInfo::hardware):
// a SimHardware store refuses a CANopen run and the other way round, an empty store takes either,
// and `store merge` refuses shards of different hardware.
#include <string>

#include <gtest/gtest.h>

#include "armrehab/store/merge.hpp"
#include "armrehab/store/study_sink.hpp"
#include "store_test_util.hpp"

namespace armrehab::store {
namespace {

using testing::TempStudyFile;

StudyInfo info(const std::string& hardware) {
  protocol::SubjectSpec s;
  s.name = "S1";
  return {"toy", "gamma: 8\n", "v1", {s}, hardware};
}

// One session of the toy study through a sink on `hardware`, with one complete trial.
void run_one(StudyStore& st, const std::string& hardware) {
  StudySink sink(st, info(hardware));
  protocol::Job job;
  job.key = "S1/A";
  job.subject = 0;
  job.robot = "able";
  job.controller = "transparent";
  job.condition = "A";
  job.trials = 1;
  (void)sink.open_job(job);
  protocol::TrialOutput t;
  t.index = 1;
  t.phase = "p";
  t.metrics = {{"x", 1.0}};
  sink.commit(job, t);
}

std::string sink_error(StudyStore& st, const std::string& hardware) {
  try {
    StudySink sink(st, info(hardware));
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(StudySinkHardware, ASimStoreRefusesACanopenRunAndTheOtherWayRound) {
  TempStudyFile a("hw_sim"), b("hw_canopen");
  {
    StudyStore st(a.path());
    run_one(st, "sim");
    EXPECT_FALSE(st.meta("hardware")) << "a SimHardware store keeps the record it always had";
    const std::string e = sink_error(st, "canopen, bus sim");
    EXPECT_NE(e.find("holds sessions run on hardware sim; this run is on canopen, bus sim"), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos);
    EXPECT_EQ(sink_error(st, "sim"), "");  // the same hardware resumes
  }
  {
    StudyStore st(b.path());
    EXPECT_EQ(sink_error(st, "canopen, bus sim"), "");  // an empty store takes any hardware
    run_one(st, "canopen, bus sim");
    EXPECT_EQ(st.meta("hardware").value_or(""), "canopen, bus sim");
    const std::string e = sink_error(st, "sim");
    EXPECT_NE(e.find("holds sessions run on hardware canopen, bus sim; this run is on sim"), std::string::npos) << e;
    EXPECT_NE(sink_error(st, "sim, bus effects rate").find("this run is on sim, bus effects rate"), std::string::npos);
    EXPECT_EQ(sink_error(st, "canopen, bus sim"), "");
  }
}

TEST(StudySinkHardware, MergeRefusesShardsOfDifferentHardware) {
  TempStudyFile a("hw_merge_a"), b("hw_merge_b"), c("hw_merge_c"), out("hw_merge_out");
  {
    StudyStore sa(a.path()), sb(b.path()), sc(c.path());
    run_one(sa, "sim");
    run_one(sb, "canopen, bus sim");
    run_one(sc, "sim");
  }
  std::string e;
  try {
    merge_stores({a.path(), b.path()}, out.path());
  } catch (const std::exception& x) {
    e = x.what();
  }
  EXPECT_NE(e.find("differ in hardware ('sim' vs 'canopen, bus sim')"), std::string::npos) << e;
  // Two SimHardware shards (no key in either) still merge.
  TempStudyFile out2("hw_merge_out2");
  EXPECT_NO_THROW(merge_stores({a.path(), c.path()}, out2.path()));
}

}  // namespace
}  // namespace armrehab::store
