// The page of a report: its sections in order, the charts' data, and the finished HTML with
// dygraphs and the drawing script inlined (report_page.cpp).
#pragma once

#include <string>
#include <vector>

#include "cicada/runtime/json_document.hpp"

namespace cicada::runtime {

// One dygraphs chart: labels[0] names x; rows are [x, y1, y2, ...] (null: no point). With
// `bands`, each y is [low, middle, high] (a mean with its min-max band). With `categories`, x
// is an index into them (a strip plot: points only). Series named in `points` are drawn as
// points only (a scatter), the others as lines.
struct ReportChart {
  std::string title, xlabel, ylabel;
  std::vector<std::string> labels;
  Json rows = Json::array();
  bool log_y = false, steps = false, bands = false;
  std::vector<std::string> categories;
  std::vector<std::string> points;
};

class ReportPage {
 public:
  void Heading(const std::string& text);       // a section's <h2>
  void Html(const std::string& html) { body_ += html; }
  void Chart(ReportChart chart);               // drawn where it is added
  size_t charts() const { return charts_.size(); }
  std::string Finish(const std::string& title) const;

 private:
  std::string body_;
  Json charts_ = Json::array();
};

std::string HtmlEscaped(const std::string& text);
std::string NumberText(double v);  // %.6g: for drawing and prose; tables copy the files' text
// Whether a log y axis suits the rows: every y positive, spanning more than a decade.
bool LogAxisSuits(const Json& rows);

}  // namespace cicada::runtime
