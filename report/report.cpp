#include "report/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "report/episode_path.hpp"
#include "report/gnuplot.hpp"
#include "report/learning_curves.hpp"
#include "runtime/build_info.hpp"
#include "runtime/output.hpp"
#include "runtime/text.hpp"

namespace ppi::report {
namespace {

namespace fs = std::filesystem;

/// An SVG file's <svg> element, for inlining (the XML prolog and doctype dropped).
std::string inline_svg(const fs::path& p) {
  const std::string s = read_file(p).value_or("");
  const auto at = s.find("<svg");
  return at == std::string::npos ? std::string() : s.substr(at);
}

std::string file_safe(const std::string& s) {
  std::string out;
  for (char c : s) out += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_';
  return out;
}

const char* kStyle =
    "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}"
    "table{border-collapse:collapse;margin:1em 0;font-size:0.95em}"
    "th,td{padding:0.3em 0.7em;text-align:right;border-bottom:1px solid #ddd}"
    "th:nth-child(-n+3),td:nth-child(-n+3){text-align:left}tr.first td{border-top:2px solid #999}"
    "figure{margin:1.5em 0}figure svg{max-width:100%;height:auto}"
    "pre{background:#f6f6f6;padding:0.8em;overflow-x:auto;font-size:0.85em}"
    "details{margin:0.6em 0}summary{cursor:pointer}.note{color:#a33}";

}  // namespace

std::string curves_stem(const std::string& problem, const std::vector<std::string>& problems) {
  return problems.size() == 1 ? "curves" : "curves-" + file_safe(problem);
}

ReportOutput write_report(const std::vector<fs::path>& dirs, const fs::path& out, const ReportOptions& options) {
  std::vector<RunRecord> runs;
  for (const fs::path& d : dirs)
    for (const fs::path& run : run_directories(d)) runs.push_back(read_run(run));
  ReportOutput r;
  r.table = build_table(runs);
  fs::create_directories(out);
  const auto put = [&](const std::string& name, const std::string& text) {
    write_file_atomic(out / name, text);
    r.files.push_back(out / name);
  };
  put("table.md", "# Results\n\n" + r.table.markdown());
  put("table.csv", r.table.csv());
  if (options.latex) put("table.tex", r.table.latex());

  // One picture per problem.
  std::map<std::string, fs::path> pictures;
  if (options.plots) {
    for (const std::string& problem : r.table.problems) {
      std::vector<CurveSeries> series;
      CurveReferences refs;
      for (const std::string& column : r.table.columns) {
        if (ResultsTable::reference(column)) continue;
        std::vector<const RunRecord*> group;
        for (const RunRecord& run : runs)
          if (run.problem() == problem && run.column() == column) group.push_back(&run);
        if (group.empty()) continue;
        series.push_back(aggregate_curve(column, group, options.curves));
        for (const RunRecord* run : group) {
          refs.iterations = std::max(refs.iterations, run->iterations);
          // The cutoff is marked where some expert demonstration came before it.
          const bool demonstrated = std::any_of(run->curves.begin(), run->curves.end(),
                                                [](const CurvePoint& c) { return c.expert_steps > 0; });
          if (run->has_expert && demonstrated) refs.expert_until = std::max(refs.expert_until, run->expert_until);
        }
      }
      refs.measure = options.curves;
      const auto& fin = options.curves == CurveMeasure::per_step ? r.table.final_per_step[problem] : r.table.final_reward[problem];
      for (const std::string& key : reference_keys())
        if (const auto it = fin.find(key); it != fin.end() && it->second.present) refs.finals[key] = it->second.stat.mean;
      const fs::path stem = out / curves_stem(problem, r.table.problems);
      try {
        draw(curves_plot(problem, series, refs), stem);
        r.files.push_back(fs::path(stem.string() + ".png"));
        r.files.push_back(fs::path(stem.string() + ".svg"));
        pictures[problem] = fs::path(stem.string() + ".svg");
      } catch (const PlotError& e) {
        r.warnings.push_back(fmt::format("the learning curves were not drawn: {}", e.what()));
        break;
      }
    }
  }

  // A picture of the first test episode early and late, per problem, where a run recorded one
  // (a world with a picture: the snake's corridor).
  std::map<std::string, fs::path> path_pictures;
  if (options.plots) {
    for (const std::string& problem : r.table.problems)
      for (const RunRecord& run : runs) {
        if (run.problem() != problem) continue;
        const std::optional<RecordedPaths> paths = read_paths(run.dir);
        if (!paths) continue;
        const fs::path stem = out / (r.table.problems.size() == 1 ? std::string("path") : "path-" + file_safe(problem));
        try {
          draw(path_plot(*paths), stem);
          r.files.push_back(fs::path(stem.string() + ".png"));
          r.files.push_back(fs::path(stem.string() + ".svg"));
          path_pictures[problem] = fs::path(stem.string() + ".svg");
        } catch (const PlotError& e) {
          r.warnings.push_back(fmt::format("the episode picture was not drawn: {}", e.what()));
        }
        break;
      }
  }

  // report.html: self-contained (inline SVG, inline style), readable offline.
  std::string html = fmt::format("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>ppi report</title>"
                                 "<style>{}</style></head><body>\n<h1>ppi report</h1>\n",
                                 kStyle);
  html += fmt::format("<p>{} run{} · written by ppi {} · Table 1 layout (Doshi-Velez, Wingate, Roy &amp; Tenenbaum 2010)</p>\n",
                      runs.size(), runs.size() == 1 ? "" : "s", PPI_VERSION);
  html += "<h2>Rewards</h2>\n" + r.table.html();
  html += "<p>" + text::html_escaped(kTableFootnote) + "</p>\n";
  if (!r.table.notes.empty()) {
    html += "<p class=\"note\">Not finished:</p><ul>";
    for (const auto& n : r.table.notes) html += "<li class=\"note\">" + text::html_escaped(n) + "</li>";
    html += "</ul>\n";
  }
  if (!pictures.empty()) {
    html += "<h2>Learning curves</h2>\n";
    for (const auto& [problem, svg] : pictures)
      html += fmt::format("<figure>{}<figcaption>{}: mean {} over trials against interactions, shaded: 95% CI; "
                          "files {}.png and .svg</figcaption></figure>\n",
                          inline_svg(svg), text::html_escaped(problem),
                          options.curves == CurveMeasure::per_step ? "test reward per step" : "test return",
                          text::html_escaped(svg.stem().string()));
  }
  if (!path_pictures.empty()) {
    html += "<h2>Episodes</h2>\n";
    for (const auto& [problem, svg] : path_pictures)
      html += fmt::format("<figure>{}<figcaption>{}: the first test episode after the first and the last update of a "
                          "trial; files {}.png and .svg</figcaption></figure>\n",
                          inline_svg(svg), text::html_escaped(problem), text::html_escaped(svg.stem().string()));
  }
  for (const auto& w : r.warnings) html += "<p class=\"note\">" + text::html_escaped(w) + "</p>\n";
  html += "<h2>Runs</h2>\n";
  for (const RunRecord& run : runs) {
    const nlohmann::json& j = run.run;
    html += fmt::format("<details><summary>{} — {} on {}, seed {}, status {}, {} of {} trials</summary>\n",
                        text::html_escaped(run.dir.string()), text::html_escaped(ResultsTable::heading(run.column())),
                        text::html_escaped(run.problem()), run.seed, text::html_escaped(run.status), run.complete.size(),
                        run.trials_planned);
    nlohmann::json settings = {{"command_line", j.value("command_line", "")},
                               {"seed", run.seed},
                               {"threads", j.value("threads", 0)},
                               {"started", j.value("started", "")},
                               {"finished", j.value("finished", "")},
                               {"seconds", j.value("seconds", nlohmann::json::object())},
                               {"protocol", j.value("protocol", nlohmann::json::object())},
                               {"overrides", j.value("overrides", nlohmann::json::array())},
                               {"ppi_version", j.value("ppi_version", "")},
                               {"versions", j.value("versions", nlohmann::json::object())}};
    html += "<pre>" + text::html_escaped(settings.dump(2)) + "</pre>\n<p>The resolved spec:</p><pre>" +
            text::html_escaped(j.value("spec", "")) + "</pre></details>\n";
  }
  html += "</body></html>\n";
  put("report.html", html);
  return r;
}

}  // namespace ppi::report
