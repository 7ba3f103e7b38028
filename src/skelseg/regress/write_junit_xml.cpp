#include "skelseg/regress/write_junit_xml.h"

#include <cstdio>

#include "skelseg/io/write_file_atomically.h"

namespace skelseg {

namespace {

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", s);
  return buf;
}

// Everything a reader of the testcase wants besides the verdict.
std::string system_out(const RegressScanResult& scan) {
  std::string s = "scan " + scan.dataset.scan.string() + "\nannotations " + scan.dataset.annotations.string() +
                  "\noutputs " + scan.run_dir.string() + "\n";
  if (!scan.baseline_dir.empty()) s += "baseline " + scan.baseline_dir.string() + "\n";
  if (scan.comparison) {
    for (const RegressCheck& c : scan.comparison->checks) s += (c.passed() ? "ok   " : "FAIL ") + c.message() + "\n";
    const nlohmann::json& m = scan.comparison->measures;
    s += "timing (not gated): wall_s " + m.value("wall_s", nlohmann::json(nullptr)).dump() + ", baseline " +
         m.value("baseline_wall_s", nlohmann::json(nullptr)).dump() + "\n";
  }
  return s;
}

}  // namespace

std::string xml_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        if (c < 0x20 && ch != '\n' && ch != '\t') break;  // not allowed in XML 1.0
        out += ch;
    }
  }
  return out;
}

std::string regress_junit_xml(const RegressSummary& summary) {
  size_t failures = 0, errors = 0;
  for (const RegressScanResult& s : summary.scans) {
    if (s.status == RegressStatus::regressed || s.status == RegressStatus::no_baseline) ++failures;
    if (s.status == RegressStatus::bad_input || s.status == RegressStatus::internal) ++errors;
  }
  const std::string counts = " tests=\"" + std::to_string(summary.scans.size()) + "\" failures=\"" +
                             std::to_string(failures) + "\" errors=\"" + std::to_string(errors) + "\" time=\"" +
                             seconds(summary.wall_s) + "\"";
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += "<testsuites name=\"skelseg regress\"" + counts + ">\n";
  x += "  <testsuite name=\"skelseg regress\"" + counts + " timestamp=\"" + xml_escape(summary.started_utc) + "\">\n";
  for (const RegressScanResult& s : summary.scans) {
    x += "    <testcase classname=\"skelseg.regress\" name=\"" + xml_escape(s.dataset.id) + "\" time=\"" +
         seconds(s.wall_s) + "\">\n";
    if (s.status == RegressStatus::regressed && s.comparison) {
      const auto failed = s.comparison->failed();
      std::string message = failed.front()->message();
      if (failed.size() > 1) message += " (+" + std::to_string(failed.size() - 1) + " more)";
      std::string body;
      for (const RegressCheck* c : failed) body += c->message() + "\n";
      x += "      <failure type=\"regression\" message=\"" + xml_escape(message) + "\">" + xml_escape(body) +
           "</failure>\n";
    } else if (s.status == RegressStatus::no_baseline) {
      x += "      <failure type=\"no_baseline\" message=\"" + xml_escape(s.error) + "\"/>\n";
    } else if (s.status == RegressStatus::bad_input || s.status == RegressStatus::internal) {
      x += std::string("      <error type=\"") + regress_status_name(s.status) + "\" message=\"" + xml_escape(s.error) +
           "\"/>\n";
    }
    x += "      <system-out>" + xml_escape(system_out(s)) + "</system-out>\n";
    x += "    </testcase>\n";
  }
  x += "  </testsuite>\n</testsuites>\n";
  return x;
}

void write_junit_xml(const RegressSummary& summary, const std::filesystem::path& path) {
  write_file_atomically(path.string(), regress_junit_xml(summary));
}

}  // namespace skelseg
