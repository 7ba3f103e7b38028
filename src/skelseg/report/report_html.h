// report.html: one self-contained page (images embedded as data: URIs, no external
// resource) that a person reads without a 3D tool: the job's figures and the tables
// of report.json (outputs, ground, nodes, clean-up, segmentation, mesh, warnings, stages
// with time and cache status).
//
// In : the report (report.json's content, FORMATS.md section 3) and the figure sections
//      (PNG bytes with titles and captions), in page order.
// Out: the page's HTML (UTF-8). A small inline script marks <body data-images="ok N">
//      once all N images have decoded ("broken K" otherwise), so a browser test can tell.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace skelseg {

struct ReportFigure {
  std::string title;
  std::string caption;
  std::string png;  // PNG bytes
};

struct ReportSection {
  std::string title;
  std::string intro;  // one paragraph of plain text, may be empty
  std::vector<ReportFigure> figures;
};

std::string report_html(const nlohmann::json& report, const std::vector<ReportSection>& sections);

// Text made safe for HTML element content and attribute values.
std::string html_escape(const std::string& text);

// The end of a page: the inline script that marks <body data-images="ok N"> (or "broken
// K") once its images decoded, and the closing tags. Shared by report.html and
// `skelseg regress`'s summary.html, which the browser tests read the same way.
std::string html_page_end();

// v with `digits` digits after the point ("%.*f").
std::string format_fixed(double v, int digits);

}  // namespace skelseg
