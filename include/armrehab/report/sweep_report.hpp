#pragma once
// A sweep's studies and its report (docs/cluster.md, "Sweeps"): each point's study loaded from its
// configuration, each point's claims checked from what the sweep store holds of it, and for each
// claim a table and a heat map of its value and verdict over the axes.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "armrehab/protocol/runner.hpp"
#include "armrehab/protocol/subjects.hpp"
#include "armrehab/protocol/sweep.hpp"
#include "armrehab/protocol/study_hardware.hpp"
#include "armrehab/report/study_loader.hpp"
#include "armrehab/store/study_store.hpp"

namespace armrehab::report {

// One point's study, as `armrehab study NAME --config POINT.yaml` would run it.
using PointStudy = LoadedStudy;

// Loads the point's study from config_path (the point's configuration, written by the caller) with
// its special parameters applied (load_study). The study's loader checks every value's range and
// throws std::invalid_argument naming the key; the caller adds the point. Every session runs on
// hardware (protocol::set_hardware: the point's recorded configuration says which).
inline PointStudy load_point_study(const std::string& study, const std::string& config_path,
                                   const std::map<std::string, std::string>& special,
                                   const protocol::StudyHardware& hardware = {}) {
  StudyLoadOptions o;
  o.special = special;
  o.hardware = hardware;
  return load_study(study, config_path, o);
}

// The claims of one point from the sweep store: its sessions copied (tag stripped) into a store in
// memory, then checked by the study's own claims code.
std::vector<store::Claim> point_claims(const store::StudyStore& sweep_store, const protocol::SweepPoint& point,
                                       const PointStudy& study);

// A claim's headline number: the first number of its value text after the first ": " if it has
// one ("Kd at trial 1: 6.6667" -> 6.6667), else of the whole text; NaN if it has none.
double claim_number(const std::string& value);

// dir/index.html (for each claim: a table of its value and verdict at every point, and its heat
// map), dir/sweep_claims.csv, and for each claim dir/sweep_<id>.{gp,dat,png,svg}: the first two
// axes with more than one value drawn (x, y), the others as panels; a cell's colour is the claim's
// headline number, its label the verdict. claims[i] are point i's.
void write_sweep_report(const protocol::SweepSpec& spec, const std::vector<std::vector<store::Claim>>& claims,
                        const std::string& dir);

}  // namespace armrehab::report
