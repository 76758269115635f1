#include "results/report_page.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "dygraphs_source.hpp"  // generated from libjs-dygraphs (core/runtime/CMakeLists.txt)

namespace cicada::runtime {

namespace {

constexpr const char* kStyle = R"(
body{font-family:sans-serif;margin:1.5em auto;max-width:1100px;color:#222}
h1{font-size:1.5em;margin-bottom:.2em} h2{font-size:1.2em;border-bottom:1px solid #ccc;margin-top:1.6em}
table{border-collapse:collapse;margin:.5em 0} td,th{border:1px solid #ccc;padding:2px 8px;text-align:left;font-size:.9em}
td.num{text-align:right;font-family:monospace} .chart{width:100%;height:320px;margin:.6em 0 1.8em 0}
.bar{position:relative;width:160px;height:10px;background:#eee;border:1px solid #aaa}
.bar span{position:absolute;top:-2px;width:3px;height:14px;background:#1f77b4}
.atbound{color:#b00;font-weight:bold} .meta{color:#555;font-size:.9em} pre{font-size:.8em;background:#f6f6f6;padding:.5em;overflow:auto}
#report-status{display:none}
)";

// Draws every chart, then says what it drew in #report-status (read by the browser tests):
// per chart its series count and whether its canvas holds any painted pixel.
constexpr const char* kDrawScript = R"(
(function(){
  var errors = [];
  window.addEventListener('error', function(e){ errors.push(String(e.message)); });
  var charts = JSON.parse(document.getElementById('report-data').textContent);
  var drawn = [];
  charts.forEach(function(c, i){
    var div = document.getElementById('chart-' + i);
    try {
      var cats = c.categories;
      var opts = {labels: c.labels, title: c.title, xlabel: c.xlabel, ylabel: c.ylabel, logscale: c.log_y,
                  stepPlot: c.steps, customBars: c.bands, connectSeparatedPoints: !cats.length,
                  legend: 'always', labelsSeparateLines: false, animatedZooms: false};
      if (cats.length) {
        opts.drawPoints = true; opts.strokeWidth = 0; opts.yRangePad = 12; opts.pointSize = 4; opts.highlightCircleSize = 5;
        opts.dateWindow = [-0.5, cats.length - 0.5];
        opts.axes = {x: {valueFormatter: function(x){ return cats[Math.round(x)] || ''; },
                         axisLabelFormatter: function(x){ return Math.abs(x - Math.round(x)) < 1e-9 ? (cats[Math.round(x)] || '') : ''; },
                         ticker: function(){ return cats.map(function(n, k){ return {v: k, label: n}; }); }}};
      }
      if (c.points.length) {
        opts.series = {};
        c.points.forEach(function(n){ opts.series[n] = {strokeWidth: 0, drawPoints: true, pointSize: 2}; });
      }
      var g = new Dygraph(div, c.rows, opts);
      var canvas = div.querySelector('canvas');
      var painted = false;
      div.querySelectorAll('canvas').forEach(function(cv){
        var px = cv.getContext('2d').getImageData(0, 0, cv.width, cv.height).data;
        for (var k = 3; k < px.length && !painted; k += 4) painted = px[k] !== 0;
      });
      drawn.push({title: c.title, series: g.numColumns() - 1, painted: painted && !!canvas});
    } catch (e) { errors.push(String(e)); }
  });
  var s = document.getElementById('report-status');
  s.textContent = JSON.stringify({charts: drawn, errors: errors});
  s.setAttribute('data-state', 'drawn');
})();
)";

// Text inside <script>: "</script" (any case) would end the element early; "<\/" means "</" in
// JS strings, regular expressions and JSON alike. In the JSON data, "<!--" becomes "\u003c!--".
std::string ScriptSafe(const std::string& text, bool json) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    const bool closes = text[i] == '<' && i + 8 <= text.size() && text[i + 1] == '/' &&
                        std::equal(text.begin() + i + 2, text.begin() + i + 8, "script",
                                   [](char a, char b) { return std::tolower(static_cast<unsigned char>(a)) == b; });
    if (closes) out += "<\\/";
    else if (json && text.compare(i, 4, "<!--") == 0) out += "\\u003c", ++i, out += "!";
    else out += text[i];
  }
  return out;
}

}  // namespace

std::string HtmlEscaped(const std::string& text) {
  std::string out;
  for (char c : text) {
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

std::string NumberText(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "NaN" : (v > 0 ? "Infinity" : "-Infinity");
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

bool LogAxisSuits(const Json& rows) {
  double lo = INFINITY, hi = -INFINITY;
  for (const Json& r : rows)
    for (size_t i = 1; i < r.size(); ++i) {
      const Json& v = r[i].is_array() ? r[i][0] : r[i];
      if (!v.is_number()) continue;
      if (!(v.get<double>() > 0)) return false;
      lo = std::fmin(lo, v.get<double>()), hi = std::fmax(hi, (r[i].is_array() ? r[i][2] : r[i]).get<double>());
    }
  return hi > 10 * lo;  // a log axis over less than a decade labels every tick alike
}

void ReportPage::Heading(const std::string& text) { body_ += "<h2>" + HtmlEscaped(text) + "</h2>\n"; }

void ReportPage::Chart(ReportChart c) {
  body_ += "<div class=\"chart\" id=\"chart-" + std::to_string(charts_.size()) + "\"></div>\n";
  charts_.push_back({{"title", c.title}, {"xlabel", c.xlabel}, {"ylabel", c.ylabel}, {"labels", c.labels},
                     {"rows", std::move(c.rows)}, {"log_y", c.log_y}, {"steps", c.steps}, {"bands", c.bands},
                     {"categories", c.categories}, {"points", c.points}});
}

std::string ReportPage::Finish(const std::string& title) const {
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
                     HtmlEscaped(title) + "</title>\n<style>" + kDygraphsCss + kStyle + "</style>\n<script>" +
                     ScriptSafe(kDygraphsJs, false) + "</script>\n</head>\n<body>\n";
  html += body_;
  html += "<div id=\"report-status\" data-state=\"loading\"></div>\n";
  // Numbers that JSON cannot hold (a diverged run's inf) are null: no point drawn.
  html += "<script type=\"application/json\" id=\"report-data\">" +
          ScriptSafe(charts_.dump(-1, ' ', false, Json::error_handler_t::replace), true) + "</script>\n";
  html += "<script>" + std::string(kDrawScript) + "</script>\n</body>\n</html>\n";
  return html;
}

}  // namespace cicada::runtime
