#include "skelseg/regress/regress_summary.h"

#include <algorithm>

#include "skelseg/core/error.h"

namespace skelseg {

const char* regress_status_name(RegressStatus status) {
  switch (status) {
    case RegressStatus::passed: return "passed";
    case RegressStatus::regressed: return "regressed";
    case RegressStatus::no_baseline: return "no_baseline";
    case RegressStatus::updated: return "updated";
    case RegressStatus::bad_input: return "bad_input";
    case RegressStatus::internal: return "internal";
  }
  return "internal";
}

size_t RegressSummary::count(RegressStatus status) const {
  return size_t(std::count_if(scans.begin(), scans.end(), [&](const auto& s) { return s.status == status; }));
}

int RegressSummary::exit_code() const {
  if (count(RegressStatus::bad_input) > 0) return kExitBadInput;
  if (count(RegressStatus::internal) > 0) return kExitInternal;
  if (update_refused || count(RegressStatus::regressed) > 0 || count(RegressStatus::no_baseline) > 0)
    return kExitRegression;
  return kExitOk;
}

}  // namespace skelseg
