#pragma once
// Private to the report layer: where a study keeps the units of its summary metrics.

#include <optional>
#include <string>

#include "armrehab/store/study_store.hpp"

namespace armrehab::report::detail {

// The meta key "metric_unit.<metric>", if the study recorded it and it is not empty.
inline std::optional<std::string> metric_unit(const store::StudyStore& store,
                                              const std::string& metric) {
  auto u = store.meta("metric_unit." + metric);
  if (u && u->empty()) return std::nullopt;
  return u;
}

}  // namespace armrehab::report::detail
