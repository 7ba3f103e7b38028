#include "skelseg/report/report_html.h"

#include <cctype>
#include <cstdio>
#include <sstream>

#include "skelseg/report/base64_encode.h"

namespace skelseg {

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

namespace {

using nlohmann::json;

// A JSON value as short text: numbers with a sensible precision, arrays inline.
std::string text_of(const json& v, int digits = 4) {
  if (v.is_null()) return "-";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
  if (v.is_number()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v.get<double>());
    return buf;
  }
  if (v.is_array()) {
    std::string s = "[";
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + text_of(v[i], digits);
    return s + "]";
  }
  return v.dump();
}

const json& at(const json& j, const char* key) {
  static const json null_value;
  return j.is_object() && j.contains(key) ? j.at(key) : null_value;
}

void key_value_table(std::ostringstream& h, const json& object) {
  h << "<table>";
  for (const auto& [k, v] : object.items())
    h << "<tr><th>" << html_escape(k) << "</th><td>" << html_escape(text_of(v)) << "</td></tr>";
  h << "</table>\n";
}

}  // namespace

std::string report_html(const json& report, const std::vector<ReportSection>& sections) {
  std::ostringstream h;
  const std::string name = text_of(at(report, "name"));
  size_t images = 0;
  for (const auto& s : sections) images += s.figures.size();
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<title>skelseg report: " << html_escape(name) << "</title>\n"
    << "<style>\n"
       "body{font-family:sans-serif;margin:1.5em;max-width:1400px;color:#222}\n"
       "table{border-collapse:collapse;margin:0.5em 0 1em}\n"
       "th,td{border:1px solid #ccc;padding:2px 8px;text-align:left;font-size:13px}\n"
       "th{background:#f2f2f2}\n"
       "figure{display:inline-block;margin:0 1em 1em 0;vertical-align:top}\n"
       "figure img{border:1px solid #ccc;max-width:100%}\n"
       "figcaption{font-size:12px;max-width:480px}\n"
       ".miss{color:#a40}.hit{color:#070}\n"
       "</style>\n</head>\n"
    << "<body data-images=\"pending " << images << "\">\n";
  h << "<h1>" << html_escape(name) << "</h1>\n<p>skelseg " << html_escape(text_of(at(report, "skelseg_version")))
    << ", pipeline " << html_escape(text_of(at(report, "pipeline"))) << ", "
    << html_escape(text_of(at(at(report, "scan"), "frames"))) << " frames from "
    << html_escape(text_of(at(at(report, "scan"), "path"))) << ", " << html_escape(text_of(at(report, "wall_s"), 3))
    << " s in all.</p>\n";

  const json& outputs = at(report, "outputs");
  if (outputs.is_object() && !outputs.empty()) {
    h << "<p>Outputs:";
    for (const auto& [kind, file] : outputs.items())
      h << " <a href=\"" << html_escape(text_of(file)) << "\">" << html_escape(text_of(file)) << "</a>";
    h << "</p>\n";
  }
  if (const json& warnings = at(report, "warnings"); warnings.is_array() && !warnings.empty()) {
    h << "<h2>Warnings</h2>\n<ul>";
    for (const auto& w : warnings) h << "<li>" << html_escape(w.is_string() ? w.get<std::string>() : w.dump()) << "</li>";
    h << "</ul>\n";
  }

  for (const ReportSection& s : sections) {
    h << "<h2>" << html_escape(s.title) << "</h2>\n";
    if (!s.intro.empty()) h << "<p>" << html_escape(s.intro) << "</p>\n";
    for (const ReportFigure& f : s.figures) {
      h << "<figure><img alt=\"" << html_escape(f.title) << "\" src=\"data:image/png;base64," << base64_encode(f.png)
        << "\"><figcaption><b>" << html_escape(f.title) << "</b>" << (f.caption.empty() ? "" : ": ")
        << html_escape(f.caption) << "</figcaption></figure>\n";
    }
  }

  if (const json& nodes = at(report, "nodes"); nodes.is_object()) {
    h << "<h2>Nodes</h2>\n<table><tr><th>node</th><th>position (model, m)</th><th>radius (mm)</th>"
         "<th>radius from</th><th>position from</th><th>reprojection (px)</th></tr>";
    for (const auto& [n, v] : nodes.items()) {
      const json& r = at(v, "radius");
      h << "<tr><td>" << html_escape(n) << "</td><td>" << html_escape(text_of(at(v, "position_model"), 4)) << "</td><td>"
        << (r.is_number() ? html_escape(text_of(json(r.get<double>() * 1000.0), 3)) : "-") << "</td><td>"
        << html_escape(text_of(at(v, "radius_from"))) << "</td><td>" << html_escape(text_of(at(v, "position_from")))
        << "</td><td>" << html_escape(text_of(at(v, "reprojection_px"), 3)) << "</td></tr>";
    }
    h << "</table>\n";
  }
  for (const char* section : {"ground", "cleanup", "segmentation", "mesh", "skin"}) {
    const json& v = at(report, section);
    if (!v.is_object()) continue;
    h << "<h2>" << html_escape(std::string(1, char(std::toupper(section[0]))) + (section + 1)) << "</h2>\n";
    key_value_table(h, v);
  }

  if (const json& stages = at(report, "stages"); stages.is_array()) {
    h << "<h2>Stages</h2>\n<table><tr><th>stage</th><th>item</th><th>wall (ms)</th><th>cache</th><th>why</th>"
         "<th>counts</th></tr>";
    for (const auto& st : stages) {
      const std::string cache = text_of(at(st, "cache"));
      const json& wall = at(st, "wall_s");
      h << "<tr><td>" << html_escape(text_of(at(st, "name"))) << "</td><td>" << html_escape(text_of(at(st, "item")))
        << "</td><td>" << (wall.is_number() ? html_escape(text_of(json(wall.get<double>() * 1000.0), 3)) : "-")
        << "</td><td class=\"" << (cache == "hit" ? "hit" : "miss") << "\">" << html_escape(cache) << "</td><td>"
        << html_escape(text_of(at(st, "why"))) << "</td><td>"
        << html_escape(at(st, "counts").is_object() ? at(st, "counts").dump() : std::string("-")) << "</td></tr>";
    }
    h << "</table>\n";
  }

  h << html_page_end();
  return h.str();
}

std::string html_page_end() {
  // Lets a browser test (and a reader) see that every image decoded.
  return "<script>\n"
         "window.addEventListener('load', function () {\n"
         "  var imgs = document.images, broken = 0;\n"
         "  for (var i = 0; i < imgs.length; ++i) if (!imgs[i].complete || imgs[i].naturalWidth === 0) ++broken;\n"
         "  document.body.setAttribute('data-images', broken ? 'broken ' + broken : 'ok ' + imgs.length);\n"
         "});\n"
         "</script>\n</body>\n</html>\n";
}

std::string format_fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace skelseg
