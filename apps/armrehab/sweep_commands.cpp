// armrehab sweep FILE.yaml, armrehab store merge A.db B.db ... --out C.db (docs/cluster.md)
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "armrehab/cluster/mpi_runner.hpp"
#include "armrehab/protocol/sweep.hpp"
#include "armrehab/report/sweep_report.hpp"
#include "armrehab/store/merge.hpp"
#include "armrehab/store/study_sink.hpp"
#include "commands.hpp"
#include "shards.hpp"

#ifndef ARMREHAB_VERSION
#define ARMREHAB_VERSION "unknown"
#endif

namespace armrehab::app {
namespace {

namespace fs = std::filesystem;

struct SweepOptions {
  std::string file, db, report, json;
  std::string shard;      // "K/N": every N-th job of the sweep from the K-th (stores merged by `store merge`)
  std::string shard_dir;  // under mpirun: one store per node here
  int workers = 0;
  bool quiet = false;
  bool list = false;  // print the points, jobs and trials, run nothing
  protocol::StudyHardware hardware;  // every point's sessions
};

// Writes text to path through a temporary file and a rename, so that ranks writing the same
// file at once never read half of it.
void write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  std::ofstream(tmp) << text;
  fs::rename(tmp, path);
}

void run_sweep(const SweepOptions& o) {
  const protocol::SweepSpec spec = protocol::load_sweep(o.file);
  const std::string stem = "sweep_" + fs::path(o.file).stem().string();
  std::string db = o.db.empty() ? "out/" + stem + ".db" : o.db;
  // The node's store under --shard-dir (its jobs are chosen below, once they are built).
  if (!o.shard_dir.empty()) (void)local_jobs({}, "", o.shard_dir, stem, o.json, db);
  if (!fs::path(db).parent_path().empty()) fs::create_directories(fs::path(db).parent_path());

  // Each point's configuration beside the store, and its study loaded from it (which checks ranges).
  const std::string point_dir = db + ".points";
  fs::create_directories(point_dir);
  std::vector<report::PointStudy> studies;
  for (std::size_t p = 0; p < spec.points.size(); ++p) {
    char name[32];
    std::snprintf(name, sizeof name, "/p%04zu.yaml", p + 1);
    const std::string path = point_dir + name;
    write_atomically(path, "# " + spec.file + ", point " + spec.points[p].tag + "\n" + spec.points[p].config_yaml + "\n");
    try {
      studies.push_back(report::load_point_study(spec.study, path, spec.points[p].special, o.hardware));
    } catch (const std::exception& e) {
      throw std::invalid_argument(o.file + ": point " + spec.points[p].tag + ": " + e.what());
    }
  }

  if (o.list) {
    std::size_t jobs = 0;
    long trials = 0;
    for (const auto& st : studies) {
      jobs += st.jobs.size();
      for (const auto& j : st.jobs) trials += j.trials;
    }
    std::printf("%s sweep %s: %zu points, %zu jobs, %ld trials\n", spec.study.c_str(), o.file.c_str(),
                spec.points.size(), jobs, trials);
    for (const auto& a : spec.axes) {
      std::string values;
      for (const auto& v : a.values) values += (values.empty() ? "" : ", ") + v;
      std::printf("  %s -> %s: %s\n", a.key.c_str(), a.config_key.empty() ? "(special)" : a.config_key.c_str(),
                  values.c_str());
    }
    for (std::size_t p = 0; p < spec.points.size(); ++p) {
      std::printf("  p%04zu %s: %zu jobs\n", p + 1, spec.points[p].tag.c_str(), studies[p].jobs.size());
    }
    return;
  }

  // Under mpirun, as `study` (docs/cluster.md): rank 0 coordinates and owns the store.
  const bool mpi = cluster::launched_by_mpi();
  cluster::MpiRunOptions mo;
  mo.threads = o.workers > 0 ? o.workers : 1;
  mo.progress = !o.quiet;
  if (mpi) cluster::require_worker_ranks();
  protocol::SweepJobs jobs;
  if (mpi && cluster::mpi_world().rank != 0) {
    for (std::size_t p = 0; p < spec.points.size(); ++p) jobs.add_point(spec.points[p].tag, studies[p].jobs, studies[p].fn, nullptr);
    cluster::run_jobs_mpi(local_jobs(jobs.jobs(), o.shard, o.shard_dir, stem, o.json, db), jobs.function(), nullptr, mo);
    return;
  }

  store::StudyStore st(db);
  if (const auto held = st.meta("sweep"); held && *held != spec.text) {
    throw std::invalid_argument("sweep: " + db + " holds the results of another sweep file (give another --db, "
                                "or the sweep file it was run with: " + st.meta("sweep.file").value_or("?") + ")");
  }
  st.set_meta("sweep", spec.text);
  st.set_meta("sweep.file", spec.file);
  st.set_meta("description", studies.front().description);
  for (const auto& [metric, unit] : studies.front().units) st.set_meta("metric_unit." + metric, unit);
  std::vector<std::unique_ptr<store::StudySink>> sinks;
  for (std::size_t p = 0; p < spec.points.size(); ++p) {
    std::vector<protocol::SubjectSpec> subjects = studies[p].subjects;
    for (auto& s : subjects) s.name = spec.points[p].tag + "/" + s.name;
    sinks.push_back(std::make_unique<store::StudySink>(
        st, store::StudyInfo{studies[p].name, studies[p].config_yaml, ARMREHAB_VERSION, subjects,
                             protocol::identity(o.hardware)}));
    jobs.add_point(spec.points[p].tag, studies[p].jobs, studies[p].fn, sinks.back().get());
  }
  protocol::RunnerOptions ro;
  ro.workers = o.workers;
  ro.progress = !o.quiet;
  const std::vector<protocol::Job> to_run = local_jobs(jobs.jobs(), o.shard, o.shard_dir, stem, o.json, db);
  const protocol::RunReport run = mpi ? cluster::run_jobs_mpi(to_run, jobs.function(), &jobs, mo).run
                                      : protocol::run_jobs(to_run, jobs.function(), jobs, ro);
  const double before = std::atof(st.meta("wall_time_s").value_or("0").c_str());
  st.set_meta("wall_time_s", std::to_string(before + run.wall_s));
  for (const auto& e : run.errors) std::fprintf(stderr, "armrehab: job failed: %s\n", e.c_str());

  // Every point's claims from what the store holds of it.
  std::vector<std::vector<store::Claim>> claims;
  nlohmann::json out;
  out["sweep"] = spec.file;
  out["study"] = spec.study;
  out["db"] = db;
  out["run"] = {{"points", spec.points.size()}, {"jobs", run.jobs}, {"trials_total", run.trials_total},
                {"trials_done", run.trials_done}, {"trials_skipped", run.trials_skipped},
                {"interrupted", run.interrupted}, {"wall_s", run.wall_s}, {"errors", run.errors}};
  for (std::size_t p = 0; p < spec.points.size(); ++p) {
    claims.push_back(report::point_claims(st, spec.points[p], studies[p]));
    nlohmann::json point = {{"tag", spec.points[p].tag}};
    for (std::size_t a = 0; a < spec.axes.size(); ++a) point["parameters"][spec.axes[a].key] = spec.points[p].values[a];
    for (const auto& c : claims.back()) {
      point["claims"].push_back({{"id", c.id}, {"value", c.value}, {"holds", c.holds},
                                 {"headline_value", report::claim_number(c.value)}});
    }
    out["points"].push_back(point);
  }
  if (!o.json.empty()) {
    if (!fs::path(o.json).parent_path().empty()) fs::create_directories(fs::path(o.json).parent_path());
    std::ofstream(o.json) << out.dump(2) << "\n";
  }
  if (!o.report.empty()) report::write_sweep_report(spec, claims, o.report);
  if (!o.quiet) {
    std::printf("%s sweep: %zu points, %ld trials run, %ld already complete, %.1f s (%.2f s a point run); results in %s\n",
                spec.study.c_str(), spec.points.size(), run.trials_done, run.trials_skipped, run.wall_s,
                run.wall_s / static_cast<double>(spec.points.size()), db.c_str());
    for (std::size_t p = 0; p < spec.points.size(); ++p) {
      int held = 0;
      std::string ids;
      for (const auto& c : claims[p]) {
        held += c.holds;
        ids += std::string(" ") + (c.holds ? "" : "!") + c.id;
      }
      std::printf("  %-48s %d of %zu hold:%s\n", spec.points[p].tag.c_str(), held, claims[p].size(), ids.c_str());
    }
    if (!o.report.empty()) std::printf("report: %s/index.html\n", o.report.c_str());
  }
  if (run.interrupted) throw std::runtime_error("interrupted; rerun the same command to resume");
  if (!run.errors.empty()) throw std::runtime_error(std::to_string(run.errors.size()) + " job(s) failed");
}

}  // namespace

void register_sweep_commands(CLI::App& app) {
  static SweepOptions o;
  auto* sweep = app.add_subcommand("sweep", "Run a parameter sweep of a study into one store (resumes on rerun)");
  sweep->add_option("file", o.file, "the sweep file (studies/sweeps/*.yaml; docs/cluster.md)")->required();
  sweep->add_option("--db", o.db, "the sweep store (default: out/sweep_<file>.db)");
  sweep->add_option("--workers", o.workers, "worker threads (default: the number of cores; under mpirun 1 a rank)")
      ->check(CLI::Range(0, 256));
  sweep->add_option("--report", o.report, "write the sweep report here: per claim a table and a heat map");
  sweep->add_option("--json", o.json, "write the summary JSON (every point's claims) here");
  sweep->add_option("--shard", o.shard, "K/N: run only every N-th job of the sweep from the K-th (merge the stores)");
  sweep->add_option("--shard-dir", o.shard_dir, "under mpirun: each node's first rank coordinates the node and "
                                                "writes its own store here (merged by `store merge`)");
  sweep->add_flag("--list", o.list, "check every point's configuration and print the points, jobs and trials; run nothing");
  sweep->add_flag("--quiet", o.quiet, "no progress and no summary on the terminal");
  add_hardware_options(sweep, o.hardware);
  sweep->callback([] { run_sweep(o); });

  auto* st = app.add_subcommand("store", "Study stores: merge shards (docs/cluster.md)");
  st->require_subcommand(1);
  auto* merge = st->add_subcommand("merge", "Merge study stores (shards of one study or sweep) into a new one");
  static std::vector<std::string> inputs;
  static std::string out;
  merge->add_option("stores", inputs, "the stores to merge (A.db B.db ...)")->required();
  merge->add_option("--out", out, "the merged store (a new file)")->required();
  merge->callback([] {
    const store::MergeStats s = store::merge_stores(inputs, out);
    std::printf("merged %d stores into %s: %ld sessions, %ld trials (%ld complete in two stores, kept once), "
                "%.1f MB in %.2f s (%.0f trials/s, %.1f MB/s)\n",
                s.stores, out.c_str(), s.sessions, s.trials, s.trials_identical, s.bytes_in / 1e6, s.wall_s,
                (s.trials + s.trials_identical) / s.wall_s, s.bytes_in / 1e6 / s.wall_s);
  });
}

}  // namespace armrehab::app
