#pragma once
// What every `armrehab study NAME` command shares: its options, the store, the sink and the
// runner (threads, or under mpirun rank 0 coordinating: docs/cluster.md), and the summary's run
// and claims parts. Used by study_run_commands.cpp and patient_commands.cpp (workspace-load).

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "armrehab/protocol/runner.hpp"
#include "armrehab/protocol/study_hardware.hpp"
#include "armrehab/protocol/subjects.hpp"
#include "armrehab/store/study_store.hpp"

namespace armrehab::app {

struct StudyOptions {
  std::string config;
  std::string db;
  std::string json;
  int subjects = 0;
  int workers = 0;
  std::string shard;      // "K/N": only the jobs i with i % N == K - 1 (docs/cluster.md)
  std::string shard_dir;  // under mpirun: one store per node here
  bool quiet = false;
  protocol::StudyHardware hardware;  // every session's (--hardware, --bus; docs/canopen.md)
};

nlohmann::json number_or_null(double v);
void prepare_db_dir(const std::string& db);
void print_claims(const std::vector<store::Claim>& claims);

// The store, the sink, the runner, and the run's part of the summary. Under mpirun a worker rank
// returns with no store (rank 0 has the results).
struct StudyRun {
  std::string db;
  std::unique_ptr<store::StudyStore> store;
  protocol::RunReport run;
};

StudyRun run_study(const StudyOptions& o, const std::string& name, const std::string& description,
                   const std::string& config_yaml, const std::vector<protocol::SubjectSpec>& subjects,
                   const std::vector<protocol::Job>& all_jobs, const protocol::JobFunction& fn,
                   const std::map<std::string, std::string>& units);

nlohmann::json claims_json(const std::vector<store::Claim>& claims);

// Stores the claims, writes the summary (--json) and prints it; throws when the run was
// interrupted or a job failed.
void finish_study(const StudyOptions& o, const std::string& name, const StudyRun& r,
                  const std::vector<store::Claim>& claims, nlohmann::json out);

}  // namespace armrehab::app
