// A regression run as JUnit XML, the report format CI systems (Jenkins, GitLab, GitHub
// test reporters) read.
//
// In : the run's summary. Out: one <testsuites> with one <testsuite name="skelseg
//   regress"> and one <testcase classname="skelseg.regress" name=ID time=WALL_S> per
//   scan, in id order:
//   - regressed:   <failure type="regression" message=FIRST (+N more)> listing every failed
//                  check as "metric = value unit, limit <= L unit: X unit beyond [detail]";
//   - no_baseline: <failure type="no_baseline" message=...>;
//   - bad_input:   <error type="bad_input" message="FILE:FIELD: message">;
//   - internal:    <error type="internal" message=...>;
//   - passed, updated: no child but <system-out>;
//   and every testcase's <system-out> lists all checks and the timing beside the
//   baseline's. Text is XML-escaped (control characters other than tab and newline dropped).
// write_junit_xml writes it atomically (temp + rename); InternalError when it cannot.
#pragma once

#include <filesystem>
#include <string>

#include "skelseg/regress/regress_summary.h"

namespace skelseg {

std::string regress_junit_xml(const RegressSummary& summary);
void write_junit_xml(const RegressSummary& summary, const std::filesystem::path& path);

// Text safe in XML content and attribute values.
std::string xml_escape(const std::string& text);

}  // namespace skelseg
