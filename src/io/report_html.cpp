#include "io/report_html.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "io/atomic_file.h"
#include "io/hex_pictures.h"

namespace hexcycle::io {

namespace {

using nlohmann::json;

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string text_of(const json& v) { return html_escape(v.is_string() ? v.get<std::string>() : v.dump()); }

// The value at a '/'-separated path, or null.
const json& at_path(const json& j, const std::string& path) {
  static const json null;
  const json* cur = &j;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t end = std::min(path.find('/', start), path.size());
    const std::string key = path.substr(start, end - start);
    if (!cur->is_object() || !cur->contains(key)) return null;
    cur = &(*cur)[key];
    start = end + 1;
  }
  return *cur;
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

std::string number_cell(const json& v, int digits) {
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) return fixed(v.get<double>(), digits);
  return "&ndash;";
}

std::string css_rgb(const Rgb& c) {
  return "rgb(" + std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]) + ")";
}

// A path as the page should link or show it: relative to the page's folder.
std::string relative_to(const std::string& p, const std::filesystem::path& page_dir) {
  std::error_code ec;
  const std::filesystem::path abs = std::filesystem::absolute(p, ec);
  const std::filesystem::path dir = std::filesystem::absolute(page_dir, ec);
  const std::filesystem::path rel = abs.lexically_normal().lexically_relative(dir.lexically_normal());
  return rel.empty() ? std::filesystem::path(p).filename().string() : rel.string();
}

// The failure of a component or an assembly as one line ("stage: reason (hint)"), or "".
std::string failure_text(const json& c) {
  const json& f = at_path(c, "failure");
  if (f.is_object()) {
    std::string s = f.contains("stage") ? f["stage"].get<std::string>() + ": " : "";
    if (f.contains("reason")) s += f["reason"].get<std::string>();
    if (f.contains("hint") && f["hint"].is_string() && !f["hint"].get<std::string>().empty()) {
      s += " (" + f["hint"].get<std::string>() + ")";
    }
    return s;
  }
  if (c.contains("error") && c["error"].is_string()) return c["error"].get<std::string>();
  return "";
}

// A bar chart of one histogram of the report as inline SVG: bins of equal width labelled by
// their lower edges; `quality` colours scaled-Jacobian bins as the cut view does.
void svg_histogram(std::ostream& out, const std::string& title, const json& h, bool quality) {
  if (!h.is_object() || !h.contains("counts") || !h.contains("edges")) return;
  const json& counts = h["counts"];
  const json& edges = h["edges"];
  const std::size_t n = counts.size();
  if (n == 0 || edges.size() != n + 1) return;
  std::size_t first = 0, peak = 1;
  if (quality) {  // scaled Jacobian: from the first non-empty bin at or below 0, else from 0
    first = n / 2;
    for (std::size_t b = 0; b < n / 2; ++b) {
      if (counts[b].get<std::size_t>() > 0) {
        first = b;
        break;
      }
    }
  }
  for (std::size_t b = first; b < n; ++b) peak = std::max(peak, counts[b].get<std::size_t>());
  const int w = 380, hgt = 200, left = 44, bottom = 36, top = 24;
  const double bw = static_cast<double>(w - left - 8) / static_cast<double>(n - first);
  out << "<svg class=\"hist\" role=\"img\" width=\"" << w << "\" height=\"" << hgt << "\" viewBox=\"0 0 " << w << ' ' << hgt
      << "\" xmlns=\"http://www.w3.org/2000/svg\"><title>" << html_escape(title) << "</title>\n"
      << "<text x=\"" << left << "\" y=\"15\" font-size=\"13\">" << html_escape(title) << "</text>\n"
      << "<line x1=\"" << left << "\" y1=\"" << hgt - bottom << "\" x2=\"" << w - 8 << "\" y2=\"" << hgt - bottom
      << "\" stroke=\"#444\"/><line x1=\"" << left << "\" y1=\"" << top << "\" x2=\"" << left << "\" y2=\"" << hgt - bottom
      << "\" stroke=\"#444\"/>\n"
      << "<text x=\"" << left - 4 << "\" y=\"" << top + 4 << "\" font-size=\"10\" text-anchor=\"end\">" << peak << "</text>\n"
      << "<text x=\"" << left - 4 << "\" y=\"" << hgt - bottom << "\" font-size=\"10\" text-anchor=\"end\">0</text>\n";
  const double scale = static_cast<double>(hgt - bottom - top) / static_cast<double>(peak);
  for (std::size_t b = first; b < n; ++b) {
    const auto c = counts[b].get<std::size_t>();
    const double x = left + bw * static_cast<double>(b - first);
    const double lo = edges[b].get<double>(), hi = edges[b + 1].get<double>();
    const std::string color = quality ? css_rgb(quality_color(0.5 * (lo + hi))) : "rgb(90,120,170)";
    const double bh = scale * static_cast<double>(c);
    if (c > 0) {
      out << "<rect x=\"" << fixed(x + 1, 1) << "\" y=\"" << fixed(hgt - bottom - bh, 1) << "\" width=\"" << fixed(bw - 2, 1)
          << "\" height=\"" << fixed(bh, 1) << "\" fill=\"" << color << "\"><title>" << fixed(lo, 2) << " to "
          << (hi >= 1e29 ? std::string("&infin;") : fixed(hi, 2)) << ": " << c << "</title></rect>\n";
    }
    // Every bin's lower edge on the condition chart; every other one on the scaled Jacobian's.
    if (!quality || (b - first) % 2 == 0) {
      out << "<text x=\"" << fixed(x, 1) << "\" y=\"" << hgt - bottom + 14 << "\" font-size=\"10\" text-anchor=\"middle\">"
          << (std::abs(lo) < 1e-12 ? std::string("0") : fixed(lo, quality || lo < 10 ? 1 : 0)) << "</text>\n";
    }
  }
  if (quality) {
    out << "<text x=\"" << w - 8 << "\" y=\"" << hgt - bottom + 14 << "\" font-size=\"10\" text-anchor=\"middle\">"
        << fixed(edges[n].get<double>(), 1) << "</text>\n";
  }
  out << "<text x=\"" << (left + w) / 2 << "\" y=\"" << hgt - 6 << "\" font-size=\"11\" text-anchor=\"middle\">"
      << (quality ? "scaled Jacobian (1 is a cube)" : "condition number \xce\xba (3 is a cube)") << "</text>\n</svg>\n";
}

// Rows "key.sub" for the nested figures of a component, leaving out what the page shows
// elsewhere (pictures, outputs, failure, histograms, worst hex ids).
void figure_rows(std::ostream& out, const json& obj, const std::string& prefix) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    const std::string& k = it.key();
    if (k == "pictures" || k == "outputs" || k == "failure" || k == "histogram" || k == "worst_hexes") continue;
    const std::string key = prefix.empty() ? k : prefix + "." + k;
    if (it->is_object()) {
      figure_rows(out, *it, key);
    } else {
      out << "<tr><th>" << html_escape(key) << "</th><td>" << text_of(*it) << "</td></tr>\n";
    }
  }
}

// The summary row of a component or an assembly.
void summary_row(std::ostream& out, const json& c, const std::string& anchor) {
  const std::string failure = failure_text(c);
  const std::string status = c.contains("status") ? c["status"].get<std::string>() : (failure.empty() ? "meshed" : "failed");
  const bool failed = !failure.empty() || status == "failed";
  const json& q = at_path(c, "hex/quality").is_object() ? at_path(c, "hex/quality") : at_path(c, "quality");
  json hexes = at_path(c, "hex/hexes");
  if (hexes.is_null()) hexes = at_path(c, "hexes");
  json seconds = at_path(c, "seconds");
  if (seconds.is_object()) {
    double sum = 0;
    for (const json& v : seconds) sum += v.is_number() ? v.get<double>() : 0.0;
    seconds = sum;
  }
  out << "<tr" << (failed ? " class=\"failed\"" : "") << "><td><a href=\"#" << html_escape(anchor) << "\">"
      << (c.contains("name") ? text_of(c["name"]) : std::string("component")) << "</a></td><td>" << html_escape(status)
      << "</td><td>" << number_cell(at_path(c, "quads"), 0) << "</td><td>" << number_cell(hexes, 0) << "</td><td>"
      << number_cell(at_path(q, "min_scaled_jacobian"), 3) << "</td><td>" << number_cell(at_path(q, "avg_scaled_jacobian"), 3)
      << "</td><td>" << number_cell(at_path(q, "avg_condition"), 2) << "</td><td>" << number_cell(at_path(q, "max_condition"), 2)
      << "</td><td>" << number_cell(seconds, 2) << "</td><td>" << html_escape(failure) << "</td></tr>\n";
}

void summary_table(std::ostream& out, const json& list, const std::string& prefix) {
  out << "<table class=\"summary\">\n<tr><th>name</th><th>status</th><th>quads</th><th>hexes</th><th>min SJ</th>"
         "<th>mean SJ</th><th>mean &kappa;</th><th>max &kappa;</th><th>seconds</th><th>reason</th></tr>\n";
  for (std::size_t i = 0; i < list.size(); ++i) summary_row(out, list[i], prefix + std::to_string(i));
  out << "</table>\n";
}

// One section per component or assembly: failure, charts, pictures, outputs, every figure.
void detail_section(std::ostream& out, const json& c, const std::string& anchor, const std::filesystem::path& page_dir) {
  out << "<section id=\"" << html_escape(anchor) << "\">\n<h2>"
      << (c.contains("name") ? text_of(c["name"]) : std::string("component")) << "</h2>\n";
  if (c.contains("source") && c["source"].is_string()) {  // a file, or a name such as "shape:box"
    const std::string source = c["source"].get<std::string>();
    std::error_code ec;
    const bool file = std::filesystem::exists(source, ec);
    out << "<p class=\"source\">from " << html_escape(file ? relative_to(source, page_dir) : source) << "</p>\n";
  }
  const std::string failure = failure_text(c);
  if (!failure.empty()) out << "<p class=\"failure\">" << html_escape(failure) << "</p>\n";
  const json& q = at_path(c, "hex/quality").is_object() ? at_path(c, "hex/quality") : at_path(c, "quality");
  if (q.is_object() && q.contains("histogram")) {
    out << "<div class=\"charts\">\n";
    svg_histogram(out, "hexes by scaled Jacobian", at_path(q, "histogram/scaled_jacobian"), true);
    svg_histogram(out, "hexes by condition number", at_path(q, "histogram/condition"), false);
    out << "</div>\n";
  }
  if (c.contains("pictures") && c["pictures"].is_array()) {
    out << "<div class=\"pictures\">\n";
    for (const json& p : c["pictures"]) {
      const std::string file = p.contains("file") ? p["file"].get<std::string>() : "";  // relative to the page
      const std::string caption = p.contains("caption") ? p["caption"].get<std::string>() : file;
      out << "<figure><img src=\"" << html_escape(file) << "\" alt=\"" << html_escape(caption) << "\"><figcaption>"
          << html_escape(caption) << "</figcaption></figure>\n";
    }
    out << "</div>\n";
  }
  if (c.contains("outputs") && c["outputs"].is_array() && !c["outputs"].empty()) {
    out << "<p class=\"outputs\">files:";
    for (const json& f : c["outputs"]) {
      const std::string rel = relative_to(f.get<std::string>(), page_dir);
      out << " <a href=\"" << html_escape(rel) << "\">" << html_escape(rel) << "</a>";
    }
    out << "</p>\n";
  }
  if (c.contains("options")) {
    out << "<details><summary>options</summary>\n<table>\n";
    figure_rows(out, c["options"], "");
    out << "</table>\n</details>\n";
  }
  out << "<details><summary>all figures</summary>\n<table>\n";
  json rest = c;
  rest.erase("options");
  rest.erase("source");
  rest.erase("name");
  if (!failure.empty() && rest.contains("hex") && rest["hex"].is_object()) rest["hex"].erase("reason");  // shown above
  figure_rows(out, rest, "");
  out << "</table>\n</details>\n</section>\n";
}

}  // namespace

void write_report_html(const std::string& path, const nlohmann::json& report) {
  const std::filesystem::path page_dir = std::filesystem::path(path).parent_path();
  AtomicFile file(path);
  std::ostream& out = file.stream();
  const std::string title = "hexcycle report: " + (report.contains("job") ? text_of(report["job"]) : std::string("job"));
  out << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" << title << "</title>\n"
      << "<style>body{font-family:sans-serif;margin:2em auto;max-width:72em;padding:0 1em;color:#222}"
         "table{border-collapse:collapse;margin:1em 0}th,td{border:1px solid #bbb;padding:.2em .6em;text-align:left;"
         "font-size:90%;overflow-wrap:anywhere}th{background:#eee}table.summary td{text-align:right}"
         "table.summary td:first-child,table.summary td:nth-child(2),table.summary td:last-child{text-align:left}"
         "tr.failed td{color:#b00;background:#fdecec}.failure{color:#b00;background:#fdecec;padding:.4em .6em;"
         "border-left:4px solid #b00}.charts{display:flex;flex-wrap:wrap;gap:1em}.pictures{display:flex;flex-wrap:wrap;"
         "gap:1em}figure{margin:.5em 0}img{max-width:23em;width:100%;border:1px solid #ddd}figcaption{font-size:85%;"
         "color:#555}.source,.outputs{font-size:90%;color:#555;overflow-wrap:anywhere}section{border-top:1px solid #ccc;"
         "margin-top:2em}</style>\n</head>\n<body>\n";
  out << "<h1>" << title << "</h1>\n<p>";
  if (report.contains("hexcycle_version")) out << "hexcycle " << text_of(report["hexcycle_version"]);
  if (report.contains("density")) out << " &middot; density " << text_of(report["density"]);
  const std::size_t comps = report.contains("components") ? report["components"].size() : 0;
  out << " &middot; " << comps << " component" << (comps == 1 ? "" : "s");
  if (report.contains("failed")) out << ", " << text_of(report["failed"]) << " failed";
  out << "</p>\n";
  if (comps > 0) {
    out << "<h2>Summary</h2>\n";
    summary_table(out, report["components"], "c");
  }
  if (report.contains("assemblies") && report["assemblies"].is_array() && !report["assemblies"].empty()) {
    out << "<h2>Assemblies</h2>\n";
    summary_table(out, report["assemblies"], "a");
  }
  if (report.contains("options")) {
    out << "<details><summary>job options</summary>\n<table>\n";
    figure_rows(out, report["options"], "");
    out << "</table>\n</details>\n";
  }
  for (std::size_t i = 0; i < comps; ++i) detail_section(out, report["components"][i], "c" + std::to_string(i), page_dir);
  if (report.contains("assemblies") && report["assemblies"].is_array()) {
    for (std::size_t i = 0; i < report["assemblies"].size(); ++i) {
      detail_section(out, report["assemblies"][i], "a" + std::to_string(i), page_dir);
    }
  }
  out << "</body>\n</html>\n";
  file.commit();
}

}  // namespace hexcycle::io
