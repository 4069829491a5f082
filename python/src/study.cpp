// armrehab.Study: a study store opened read-only, its tables as columns (dicts of lists or
// arrays, which armrehab/study.py turns into pandas DataFrames), a trial's signals as numpy
// arrays that own the samples the store read (no further copy), and the run of a named study.
#include <cmath>
#include <filesystem>
#include <memory>
#include <set>
#include <stdexcept>

#include <pybind11/stl.h>

#include "armrehab/report/study_run.hpp"
#include "armrehab/store/study_store.hpp"
#include "bindings.hpp"

namespace armrehab::python {
namespace {

class StudyReader {
 public:
  explicit StudyReader(const std::string& path) {
    if (!std::filesystem::is_regular_file(path)) {
      PyErr_SetString(PyExc_FileNotFoundError, (path + ": no such study file").c_str());
      throw py::error_already_set();
    }
    store_ = std::make_unique<store::StudyStore>(path, store::OpenMode::kReadOnly);
  }

  const std::string& path() const { return store_->path(); }

  std::optional<std::string> meta(const std::string& key) const { return store_->meta(key); }

  py::dict subjects() const {
    std::vector<store::SubjectRecord> rows;
    {
      py::gil_scoped_release release;
      rows = store_->subjects();
    }
    py::list id, name, mass, height, params;
    for (const auto& s : rows) {
      id.append(s.id);
      name.append(s.name);
      mass.append(s.body_mass);
      height.append(s.height);
      params.append(s.parameters_json);
    }
    py::dict d;
    d["id"] = id;
    d["name"] = name;
    d["body_mass"] = mass;
    d["height"] = height;
    d["parameters_json"] = params;
    return d;
  }

  py::dict sessions() const {
    std::vector<store::SessionRecord> rows;
    {
      py::gil_scoped_release release;
      rows = store_->sessions();
    }
    py::list id, subject, key, robot, controller, condition, config, version, seed, created;
    for (const auto& s : rows) {
      id.append(s.id);
      subject.append(s.subject_id);
      key.append(s.job_key);
      robot.append(s.robot);
      controller.append(s.controller);
      condition.append(s.condition);
      config.append(s.config_yaml);
      version.append(s.software_version);
      seed.append(s.seed);
      created.append(s.created_unix);
    }
    py::dict d;
    d["id"] = id;
    d["subject_id"] = subject;
    d["job_key"] = key;
    d["robot"] = robot;
    d["controller"] = controller;
    d["condition"] = condition;
    d["config_yaml"] = config;
    d["software_version"] = version;
    d["seed"] = seed;
    d["created_unix"] = created;
    return d;
  }

  // The trials table and one column per metric (NaN where a trial lacks it), and the events of
  // every trial when with_events.
  std::vector<store::TrialRecord> all_trials() const {
    py::gil_scoped_release release;
    std::vector<store::TrialRecord> out;
    for (const auto& s : store_->sessions()) {
      for (auto& t : store_->trials(s.id)) out.push_back(std::move(t));
    }
    return out;
  }

  py::dict trials() const {
    const std::vector<store::TrialRecord> rows = all_trials();
    std::set<std::string> metric_names;
    for (const auto& t : rows)
      for (const auto& [k, v] : t.metrics) metric_names.insert(k);
    py::list id, session, idx, phase, condition, t_start, t_end, status;
    std::map<std::string, std::vector<double>> metrics;
    for (const auto& t : rows) {
      id.append(t.id);
      session.append(t.session_id);
      idx.append(t.index);
      phase.append(t.phase);
      condition.append(t.condition);
      t_start.append(t.t_start);
      t_end.append(t.t_end);
      status.append(t.status == store::TrialStatus::kComplete ? "complete" : "aborted");
      for (const std::string& k : metric_names) {
        const auto it = t.metrics.find(k);
        metrics[k].push_back(it == t.metrics.end() ? std::nan("") : it->second);
      }
    }
    py::dict d;
    d["id"] = id;
    d["session_id"] = session;
    d["idx"] = idx;
    d["phase"] = phase;
    d["condition"] = condition;
    d["t_start"] = t_start;
    d["t_end"] = t_end;
    d["status"] = status;
    for (auto& [k, v] : metrics) {
      if (d.contains(k)) continue;  // a metric never shadows a column of the table
      d[py::str(k)] = owning_array(std::move(v));
    }
    return d;
  }

  py::dict events() const {
    const std::vector<store::TrialRecord> rows = all_trials();
    py::list trial, t, from, to, cause, joint, value, limit;
    for (const auto& r : rows) {
      for (const auto& e : r.events) {
        trial.append(r.id);
        t.append(e.t);
        from.append(e.from);
        to.append(e.to);
        cause.append(e.cause);
        joint.append(e.joint);
        value.append(e.value);
        limit.append(e.limit);
      }
    }
    py::dict d;
    d["trial_id"] = trial;
    d["t"] = t;
    d["from_state"] = from;
    d["to_state"] = to;
    d["cause"] = cause;
    d["joint"] = joint;
    d["value"] = value;
    d["limit"] = limit;
    return d;
  }

  py::dict claims() const {
    std::vector<store::Claim> rows;
    {
      py::gil_scoped_release release;
      rows = store_->claims();
    }
    py::list id, statement, source, value, holds;
    for (const auto& c : rows) {
      id.append(c.id);
      statement.append(c.statement);
      source.append(c.source);
      value.append(c.value);
      holds.append(c.holds);
    }
    py::dict d;
    d["id"] = id;
    d["statement"] = statement;
    d["source"] = source;
    d["value"] = value;
    d["holds"] = holds;
    return d;
  }

  // (channel -> samples, [(channel, unit, rate_hz)]); the arrays own the store's vectors.
  py::tuple signals(std::int64_t trial_id) const {
    std::optional<store::TrialRecord> t;
    {
      py::gil_scoped_release release;
      t = store_->trial(trial_id);
    }
    if (!t) {
      throw std::invalid_argument("trial_id: no trial " + std::to_string(trial_id) + " in " +
                                  store_->path());
    }
    py::dict data;
    py::list info;
    for (auto& s : t->signals) {
      info.append(py::make_tuple(s.channel, s.unit, s.rate_hz));
      data[py::str(s.channel)] = owning_array(std::move(s.samples));
    }
    return py::make_tuple(data, info);
  }

 private:
  std::unique_ptr<store::StudyStore> store_;
};

py::dict run_study(const std::string& name, const std::string& config, const std::string& db,
                   int workers, int subjects, int repetitions, bool extensions, bool progress,
                   const std::string& hardware, const std::string& bus, const std::string& bus_effects,
                   double trials_scale) {
  if (!(subjects >= 0 && subjects <= 100)) {
    throw std::invalid_argument("subjects: " + std::to_string(subjects) + " is outside [1, 100]");
  }
  if (!(workers >= 0 && workers <= 256)) {
    throw std::invalid_argument("workers: " + std::to_string(workers) + " is outside [0, 256]");
  }
  if (!(repetitions >= 0 && repetitions <= 100)) {
    throw std::invalid_argument("repetitions: " + std::to_string(repetitions) + " is outside [1, 100]");
  }
  report::StudyRunOptions o;
  o.config = config;
  o.db = db;
  o.workers = workers;
  o.subjects = subjects;
  o.repetitions = repetitions;
  o.extensions = extensions;
  o.trials_scale = trials_scale;
  o.progress = progress;
  o.software_version = ARMREHAB_VERSION;
  o.hardware.hardware = hardware;
  o.hardware.bus = bus;
  o.hardware.bus_effects = bus_effects;
  report::StudyRunResult r;
  {
    py::gil_scoped_release release;
    r = report::run_study(name, o);
  }
  py::list claims;
  for (const auto& c : r.claims) {
    py::dict d;
    d["id"] = c.id;
    d["statement"] = c.statement;
    d["source"] = c.source;
    d["value"] = c.value;
    d["holds"] = c.holds;
    claims.append(d);
  }
  py::dict out;
  out["study"] = r.study;
  out["db"] = r.db;
  out["trials_total"] = r.run.trials_total;
  out["trials_done"] = r.run.trials_done;
  out["trials_skipped"] = r.run.trials_skipped;
  out["interrupted"] = r.run.interrupted;
  out["wall_s"] = r.run.wall_s;
  out["errors"] = r.run.errors;
  out["claims"] = claims;
  return out;
}

}  // namespace

void bind_study(py::module_& m) {
  py::class_<StudyReader>(m, "_Study")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def_property_readonly("path", &StudyReader::path)
      .def("meta", &StudyReader::meta, py::arg("key"))
      .def("subjects", &StudyReader::subjects)
      .def("sessions", &StudyReader::sessions)
      .def("trials", &StudyReader::trials)
      .def("events", &StudyReader::events)
      .def("claims", &StudyReader::claims)
      .def("signals", &StudyReader::signals, py::arg("trial_id"));
  m.def("_study_names", &report::study_names);
  m.def("_run_study", &run_study, py::arg("name"), py::arg("config") = "", py::arg("db") = "",
        py::arg("workers") = 0, py::arg("subjects") = 0, py::arg("repetitions") = 0,
        py::arg("extensions") = false, py::arg("progress") = true, py::arg("hardware") = "sim",
        py::arg("bus") = "sim", py::arg("bus_effects") = "", py::arg("trials_scale") = 1.0);
}

}  // namespace armrehab::python
