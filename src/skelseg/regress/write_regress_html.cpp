#include "skelseg/regress/write_regress_html.h"

#include <cstdio>
#include <sstream>

#include "skelseg/report/base64_encode.h"
#include "skelseg/report/report_html.h"

namespace skelseg {

namespace {

std::string text_of(const nlohmann::json& j) {
  if (j.is_null()) return "-";
  if (j.is_string()) return j.get<std::string>();
  return j.dump();
}

std::string status_cell(RegressStatus s) {
  const char* colour = s == RegressStatus::passed || s == RegressStatus::updated ? "#070" : "#a00";
  return std::string("<td style=\"color:") + colour + ";font-weight:bold\">" + regress_status_name(s) + "</td>";
}

std::string image(const std::string& png, const std::string& alt) {
  if (png.empty()) return "<p>(nothing to draw)</p>";
  return "<img alt=\"" + html_escape(alt) + "\" src=\"data:image/png;base64," + base64_encode(png) + "\">";
}

}  // namespace

std::string regress_html(const RegressSummary& summary, const std::map<std::string, std::vector<BeforeAfterView>>& renders) {
  std::ostringstream h;
  const int code = summary.exit_code();
  const char* verdict = code == 0 ? "nothing regressed" : code == 1 ? "REGRESSED" : code == 2 ? "bad input" : "internal error";
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>skelseg regress: " << verdict
    << "</title>\n<style>\n"
       "body{font-family:sans-serif;margin:1.5em;max-width:1400px;color:#222}\n"
       "table{border-collapse:collapse;margin:0.5em 0 1em}\n"
       "th,td{border:1px solid #ccc;padding:2px 8px;text-align:left;font-size:13px}\n"
       "th{background:#f2f2f2}\n"
       "figure{display:inline-block;margin:0 1em 1em 0;vertical-align:top}\n"
       "figure img{border:1px solid #ccc;max-width:100%}\n"
       "figcaption{font-size:12px}\n"
       ".fail{color:#a00}\n"
       "</style>\n</head>\n<body data-images=\"pending\">\n";
  h << "<h1>skelseg regress: " << verdict << "</h1>\n";
  h << "<p>" << summary.scans.size() << " scans (" << summary.count(RegressStatus::passed) << " passed, "
    << summary.count(RegressStatus::regressed) << " regressed, " << summary.count(RegressStatus::no_baseline)
    << " without baseline, " << summary.count(RegressStatus::updated) << " updated, "
    << summary.count(RegressStatus::bad_input) << " bad input, " << summary.count(RegressStatus::internal)
    << " internal errors) in " << format_fixed(summary.wall_s, 1) << " s, started " << html_escape(summary.started_utc)
    << "; exit code " << code << ". Mode: " << html_escape(summary.mode) << ".</p>\n";
  h << "<p>Datasets " << html_escape(summary.datasets.string()) << ", baseline " << html_escape(summary.baseline_dir.string())
    << ", config " << html_escape(summary.config.empty() ? "(defaults)" : summary.config) << ".</p>\n";
  auto record = [&](const char* title, const nlohmann::json& b) {
    if (!b.is_object()) return;
    h << "<h2>" << title << "</h2>\n<table>\n";
    for (const char* key : {"skelseg_version", "commit", "commit_from", "dirty", "created_utc", "config"})
      if (b.contains(key)) h << "<tr><th>" << key << "</th><td>" << html_escape(text_of(b[key])) << "</td></tr>\n";
    h << "</table>\n";
  };
  record("Baseline compared with", summary.baseline);
  record("Baseline written", summary.written_baseline);
  if (summary.update_refused) h << "<p class=\"fail\">--update wrote nothing: a new output is not valid.</p>\n";
  for (const std::string& w : summary.warnings) h << "<p class=\"fail\">Warning: " << html_escape(w) << "</p>\n";

  h << "<h2>Scans</h2>\n<table>\n<tr><th>scan</th><th>status</th><th>failed checks</th><th>wall s</th>"
       "<th>baseline wall s</th></tr>\n";
  for (const RegressScanResult& s : summary.scans) {
    std::string failed, base_wall = "-";
    if (s.comparison) {
      for (const RegressCheck* c : s.comparison->failed()) failed += (failed.empty() ? "" : ", ") + c->metric;
      base_wall = text_of(s.comparison->measures.value("baseline_wall_s", nlohmann::json(nullptr)));
    }
    if (!s.error.empty()) failed = s.error;
    h << "<tr><td><a href=\"#scan-" << html_escape(s.dataset.id) << "\">" << html_escape(s.dataset.id) << "</a></td>"
      << status_cell(s.status) << "<td>" << html_escape(failed) << "</td><td>" << format_fixed(s.wall_s, 2) << "</td><td>"
      << html_escape(base_wall) << "</td></tr>\n";
  }
  h << "</table>\n<p>Timing is shown beside the baseline's but never decides a verdict.</p>\n";

  h << "<h2>Thresholds</h2>\n<table>\n";
  const nlohmann::json thresholds = regress_thresholds_json(summary.thresholds);
  for (const auto& [key, value] : thresholds.items())
    if (key != "format") h << "<tr><th>" << html_escape(key) << "</th><td>" << html_escape(text_of(value)) << "</td></tr>\n";
  h << "</table>\n";

  for (const RegressScanResult& s : summary.scans) {
    if (s.status == RegressStatus::passed) continue;
    h << "<h2 id=\"scan-" << html_escape(s.dataset.id) << "\">" << html_escape(s.dataset.id) << " ("
      << regress_status_name(s.status) << ")</h2>\n";
    if (!s.error.empty()) h << "<p class=\"fail\">" << html_escape(s.error) << "</p>\n";
    if (s.comparison) {
      h << "<table>\n<tr><th>metric</th><th>verdict</th><th>check</th></tr>\n";
      for (const RegressCheck& c : s.comparison->checks)
        h << "<tr" << (c.passed() ? "" : " class=\"fail\"") << "><td>" << html_escape(c.metric) << "</td><td>"
          << (c.passed() ? "ok" : "FAIL") << "</td><td>" << html_escape(c.message()) << "</td></tr>\n";
      h << "</table>\n";
    }
    auto it = renders.find(s.dataset.id);
    if (it == renders.end()) continue;
    for (const BeforeAfterView& v : it->second) {
      h << "<div>\n<figure>" << image(v.baseline_png, s.dataset.id + " baseline " + v.view)
        << "<figcaption>baseline, " << html_escape(v.view) << " (colour = dominant joint)</figcaption></figure>\n"
        << "<figure>" << image(v.new_png, s.dataset.id + " new " + v.view) << "<figcaption>new, "
        << html_escape(v.view) << "</figcaption></figure>\n"
        << "<figure>" << image(v.difference_png, s.dataset.id + " distance " + v.view)
        << "<figcaption>new, red = far from the baseline's surface (saturating at the surface_p95_mm "
           "threshold)</figcaption></figure>\n</div>\n";
    }
  }
  h << html_page_end();
  return h.str();
}

}  // namespace skelseg
