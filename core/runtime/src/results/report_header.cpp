#include <filesystem>

#include "results/report_sections.hpp"

namespace cicada::runtime {

namespace {

std::string ScalarText(const Json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) return NumberText(v.get<double>());
  return v.dump();
}

// "completed", or what stopped the flight and where: a tune's best run, a simulate's run.
std::string OutcomeText(const Json& m) {
  const Json* o = m.contains("outcome") ? &m["outcome"] : m.contains("best_run") ? &m["best_run"] : nullptr;
  if (!o || !o->is_object() || !o->contains("reason")) return "";
  std::string s = ScalarText((*o)["reason"]);
  if (o->contains("t_reached")) s += " at t = " + ScalarText((*o)["t_reached"]);
  if (o->contains("component")) s += " (" + ScalarText((*o)["component"]) + ")";
  if (o->contains("message")) s += ": " + ScalarText((*o)["message"]);
  return s;
}

std::string ProvenanceHtml(const Json& p) {
  if (!p.is_object()) return "";
  std::string h = "<p class=\"meta\">cicada " + HtmlEscaped(ScalarText(p.value("cicada_version", Json("?")))) +
                  ", build " + HtmlEscaped(ScalarText(p.value("build_commit", Json("?"))));
  if (p.contains("compiler") && p["compiler"].is_object())
    h += ", compiler " + HtmlEscaped(ScalarText(p["compiler"].value("id", Json(""))) + " " +
                                     ScalarText(p["compiler"].value("version", Json(""))));
  h += "</p>\n";
  if (p.contains("plugins") && p["plugins"].is_array() && !p["plugins"].empty()) {
    h += "<details><summary>Plugin libraries (" + std::to_string(p["plugins"].size()) +
         ")</summary><table><tr><th>library</th><th>components</th><th>ABI</th><th>SHA-256</th></tr>\n";
    for (const Json& l : p["plugins"]) {
      std::string names;
      for (const Json& c : l.value("components", Json::array()))
        names += (names.empty() ? "" : ", ") + ScalarText(c.value("name", Json(""))) + " " + ScalarText(c.value("version", Json("")));
      h += "<tr><td>" + HtmlEscaped(ScalarText(l.value("library", Json("")))) + "</td><td>" + HtmlEscaped(names) +
           "</td><td>" + HtmlEscaped(ScalarText(l.value("abi", Json("")))) + "</td><td class=\"num\">" +
           HtmlEscaped(ScalarText(l.value("sha256", Json("unreadable")))) + "</td></tr>\n";
    }
    h += "</table></details>\n";
  }
  return h;
}

}  // namespace

void AddHeader(ReportPage& page, const ReportFolder& folder, const Json& m, const Json& config) {
  std::string name = config.is_object() && config.contains("name") ? ScalarText(config["name"])
                                                                     : std::filesystem::path(folder.path()).filename().string();
  const std::string task = m.contains("task") ? ScalarText(m["task"]) : "simulate";
  page.Html("<h1>" + HtmlEscaped(name) + "</h1>\n<p class=\"meta\">" + HtmlEscaped(task) + " &middot; " +
            HtmlEscaped(folder.ModifiedDate("metrics.json")) + "</p>\n");
  if (config.is_object() && config.contains("description") && config["description"].is_string())
    page.Html("<p>" + HtmlEscaped(config["description"].get<std::string>()) + "</p>\n");
  page.Html(ProvenanceHtml(m.value("provenance", Json())));
  const std::string outcome = OutcomeText(m);
  if (!outcome.empty()) page.Html("<p><b>Outcome:</b> " + HtmlEscaped(outcome) + "</p>\n");
  page.Heading("Metrics");
  std::string t = "<table>\n";
  for (auto it = m.begin(); it != m.end(); ++it)
    if (it.value().is_primitive() && !it.value().is_null())
      t += "<tr><th>" + HtmlEscaped(it.key()) + "</th><td class=\"num\">" + HtmlEscaped(ScalarText(it.value())) + "</td></tr>\n";
  page.Html(t + "</table>\n");
  if (m.contains("tracking") && m["tracking"].is_array() && !m["tracking"].empty()) {
    std::string tr = "<table><tr><th>reference</th><th>output</th><th>SAE</th><th>MAE</th><th>RMSE</th><th>ISE</th></tr>\n";
    for (const Json& p : m["tracking"]) {
      tr += "<tr><td>" + HtmlEscaped(ScalarText(p.value("reference", Json("")))) + "</td><td>" +
            HtmlEscaped(ScalarText(p.value("output", Json("")))) + "</td>";
      for (const char* k : {"sae", "mae", "rmse", "ise"}) {
        std::string cell;
        for (const Json& v : p.value(k, Json::array())) cell += (cell.empty() ? "" : ", ") + ScalarText(v);
        tr += "<td class=\"num\">" + HtmlEscaped(cell) + "</td>";
      }
      tr += "</tr>\n";
    }
    page.Html("<p>Tracking</p>" + tr + "</table>\n");
  }
}

void AddResolvedConfig(ReportPage& page, const ReportFolder& folder) {
  if (!folder.Has("config.resolved.json")) return;
  page.Html("<details><summary>Resolved config (config.resolved.json)</summary><pre>" +
            HtmlEscaped(folder.Text("config.resolved.json")) + "</pre></details>\n");
}

}  // namespace cicada::runtime
