#include "study_runner.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "armrehab/cluster/mpi_runner.hpp"
#include "armrehab/store/study_sink.hpp"
#include "shards.hpp"

#ifndef ARMREHAB_VERSION
#define ARMREHAB_VERSION "unknown"
#endif

namespace armrehab::app {

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

void prepare_db_dir(const std::string& db) {
  const std::filesystem::path dir = std::filesystem::path(db).parent_path();
  if (!dir.empty()) std::filesystem::create_directories(dir);
}

void print_claims(const std::vector<store::Claim>& claims) {
  for (const auto& c : claims) {
    std::printf("  [%s] %-14s %s\n      ours: %s   (%s)\n", c.holds ? "holds" : "FAILS", c.id.c_str(),
                c.statement.c_str(), c.value.c_str(), c.source.c_str());
  }
}

StudyRun run_study(const StudyOptions& o, const std::string& name, const std::string& description,
                   const std::string& config_yaml, const std::vector<protocol::SubjectSpec>& subjects,
                   const std::vector<protocol::Job>& all_jobs, const protocol::JobFunction& fn,
                   const std::map<std::string, std::string>& units) {
  StudyRun r;
  r.db = o.db.empty() ? "out/" + name + ".db" : o.db;
  const std::vector<protocol::Job> jobs = local_jobs(all_jobs, o.shard, o.shard_dir, name, o.json, r.db);
  // Under mpirun (docs/cluster.md): rank 0 coordinates and owns the store, the others run jobs
  // with --workers threads each (default 1) and return with no store.
  const bool mpi = cluster::launched_by_mpi();
  cluster::MpiRunOptions mo;
  mo.threads = o.workers > 0 ? o.workers : 1;
  mo.progress = !o.quiet;
  if (mpi) cluster::require_worker_ranks();
  if (mpi && cluster::mpi_world().rank != 0) {
    cluster::run_jobs_mpi(jobs, fn, nullptr, mo);
    return r;
  }
  prepare_db_dir(r.db);
  r.store = std::make_unique<store::StudyStore>(r.db);
  store::describe_study(*r.store, description, units);
  store::StudySink sink(*r.store, {name, config_yaml, ARMREHAB_VERSION, subjects, protocol::identity(o.hardware)});
  protocol::RunnerOptions ro;
  ro.workers = o.workers;
  ro.progress = !o.quiet;
  r.run = mpi ? cluster::run_jobs_mpi(jobs, fn, &sink, mo).run : protocol::run_jobs(jobs, fn, sink, ro);
  store::add_wall_time(*r.store, r.run.wall_s);
  for (const auto& e : r.run.errors) std::fprintf(stderr, "armrehab: job failed: %s\n", e.c_str());
  return r;
}

nlohmann::json claims_json(const std::vector<store::Claim>& claims) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& c : claims) {
    a.push_back({{"id", c.id}, {"statement", c.statement}, {"source", c.source}, {"value", c.value},
                 {"holds", c.holds}});
  }
  return a;
}

void finish_study(const StudyOptions& o, const std::string& name, const StudyRun& r,
                  const std::vector<store::Claim>& claims, nlohmann::json out) {
  r.store->replace_claims(claims);
  out["study"] = name;
  out["db"] = r.db;
  out["run"] = {{"trials_total", r.run.trials_total}, {"trials_done", r.run.trials_done},
                {"trials_skipped", r.run.trials_skipped}, {"interrupted", r.run.interrupted},
                {"wall_s", r.run.wall_s}, {"errors", r.run.errors}};
  out["claims"] = claims_json(claims);
  if (!o.json.empty()) {
    prepare_db_dir(o.json);
    std::ofstream(o.json) << out.dump(2) << "\n";
  }
  if (!o.quiet) {
    std::printf("%s: %ld trials run, %ld already complete, %.1f s; results in %s\n", name.c_str(),
                r.run.trials_done, r.run.trials_skipped, r.run.wall_s, r.db.c_str());
    print_claims(claims);
  }
  if (r.run.interrupted) throw std::runtime_error("interrupted; rerun the same command to resume");
  if (!r.run.errors.empty()) throw std::runtime_error(std::to_string(r.run.errors.size()) + " job(s) failed");
}


}  // namespace armrehab::app
