// runs/index.html: the runs under a folder, as `cicada runs` lists them, each linking to its report.
#include <cctype>
#include <filesystem>

#include "cicada/runtime/file_writing.hpp"
#include "cicada/runtime/report.hpp"
#include "cicada/runtime/run_list.hpp"
#include "results/report_page.hpp"

namespace cicada::runtime {

namespace {
// A folder name as a relative link: every byte outside [A-Za-z0-9._-] percent-encoded.
std::string LinkTo(const std::string& name) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : name) {
    if (std::isalnum(c) || c == '.' || c == '_' || c == '-') out += static_cast<char>(c);
    else out += '%', out += hex[c >> 4], out += hex[c & 15];
  }
  return out + "/report.html";
}
}  // namespace

std::string RunIndexHtml(const std::string& dir, const Json& rows) {
  ReportPage page;
  page.Html("<h1>Runs in " + HtmlEscaped(dir) + "</h1>\n<table>\n<tr><th>name</th><th>date</th><th>task</th>"
            "<th>best fitness or outcome</th><th>status</th></tr>\n");
  for (const Json& r : rows) {
    const std::string name = r.value("name", "");
    const bool has_report = r.value("status", "") == "complete" &&
                            std::filesystem::is_regular_file(std::filesystem::path(dir) / name / "report.html");
    page.Html("<tr><td>" + (has_report ? "<a href=\"" + LinkTo(name) + "\">" + HtmlEscaped(name) + "</a>" : HtmlEscaped(name)) +
              "</td><td>" + HtmlEscaped(r.value("date", "")) + "</td><td>" + HtmlEscaped(r.value("task", "")) +
              "</td><td class=\"num\">" + HtmlEscaped(r.value("result", "")) + "</td><td>" +
              HtmlEscaped(r.value("status", "")) + "</td></tr>\n");
  }
  page.Html("</table>\n<p class=\"meta\">Written by <code>cicada report " + HtmlEscaped(dir) +
            "</code>; a run without a link has no report.html (run with --plots none, or not complete).</p>\n");
  return page.Finish("cicada runs in " + dir);
}

std::string WriteRunIndex(const std::string& dir) {
  const std::string html = RunIndexHtml(dir, ListRuns(dir));
  const std::string file = (std::filesystem::path(dir) / "index.html").string();
  WriteNewFile(file, html);
  return file;
}

}  // namespace cicada::runtime
