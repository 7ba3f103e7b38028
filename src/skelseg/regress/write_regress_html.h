// A regression run as one self-contained HTML page (summary.html; images embedded as
// data: URIs, no external resource), for a person reviewing a change.
//
// In : the run's summary and, per scan id, its before/after renders
//   (render_before_after.h; the caller renders those it wants shown, normally the
//   regressed scans). Out: the page (UTF-8): the verdict and counts, the baseline's
//   record (version, commit, when), the thresholds, one row per scan (status, failed
//   metrics, time beside the baseline's), then per scan that is not passed: its failed
//   checks, all checks, and the renders side by side (baseline | new | distance to the
//   baseline) per view. <body data-images="ok N"> is set by a small inline script once
//   all N images decoded ("broken K" otherwise), as report.html does.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "skelseg/regress/regress_summary.h"
#include "skelseg/regress/render_before_after.h"

namespace skelseg {

std::string regress_html(const RegressSummary& summary, const std::map<std::string, std::vector<BeforeAfterView>>& renders);

}  // namespace skelseg
