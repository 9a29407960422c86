#include "report/results_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <tuple>

#include "runtime/text.hpp"

namespace ppi::report {
namespace {

const std::vector<std::pair<std::string, std::string>> kPaperColumns = {
    {"ipomdp", "iPOMDP"}, {"weighted_plan", "App. 1"}, {"weighted_policy", "App. 2"}, {"joint", "App. 3"}, {"em", "EM"}};

/// Decimals that show three significant digits of v (none at or above 100).
int decimals_for(double v) {
  const double a = std::abs(v);
  if (!(a > 0) || !std::isfinite(a)) return 2;
  const int digits = static_cast<int>(std::floor(std::log10(a))) + 1;
  return std::clamp(3 - digits, 0, 6);
}

/// The trial counts of a problem's cells: "10" when all agree, else per column "iPOMDP 10, App. 3 4".
std::string trial_counts(const std::map<std::string, TableCell>& line, const std::vector<std::string>& columns) {
  std::set<int> counts;
  for (const auto& c : columns)
    if (const auto it = line.find(c); it != line.end() && it->second.present && !ResultsTable::reference(c)) counts.insert(it->second.stat.n);
  if (counts.size() <= 1) return counts.empty() ? "0" : std::to_string(*counts.begin());
  std::string s;
  for (const auto& c : columns)
    if (const auto it = line.find(c); it != line.end() && it->second.present && !ResultsTable::reference(c))
      s += fmt::format("{}{} {}", s.empty() ? "" : ", ", ResultsTable::heading(c), it->second.stat.n);
  return s;
}

/// The statistic of the values that are known (a cumulative reward read from an old run directory
/// whose curves.csv lacks some rows is NaN); no cell when none is.
TableCell cell_of(const std::vector<double>& values) {
  std::vector<double> known;
  for (double v : values)
    if (!std::isnan(v)) known.push_back(v);
  if (known.empty()) return {};
  return {MeanCi::of(known), true};
}

}  // namespace

std::string format_mean_ci(const MeanCi& m, std::string_view pm) {
  const int d = decimals_for(m.n < 2 ? m.mean : std::max(std::abs(m.mean), m.ci95));
  if (m.n < 2) return fmt::format("{:.{}f}", m.mean, d);
  return fmt::format("{:.{}f}{}{:.{}f}", m.mean, d, pm, m.ci95, d);
}

std::string ResultsTable::heading(const std::string& column) {
  if (const auto bar = column.find('|'); bar != std::string::npos)  // a sweep cell's variant
    return fmt::format("{} ({})", heading(column.substr(0, bar)), column.substr(bar + 1));
  for (const auto& [key, name] : kPaperColumns)
    if (key == column) return name;
  if (column == "random") return "random";
  if (column == "true_model") return "true model";
  if (column == "expert") return "expert";
  return column;
}

bool ResultsTable::reference(const std::string& column) {
  return std::find(reference_keys().begin(), reference_keys().end(), column) != reference_keys().end();
}

std::string ResultsTable::best(const std::map<std::string, TableCell>& line, const std::vector<std::string>& columns) {
  std::string top;
  double value = -INFINITY;
  for (const auto& c : columns) {
    if (reference(c)) continue;
    const auto it = line.find(c);
    if (it == line.end() || !it->second.present) continue;
    if (it->second.stat.mean > value) value = it->second.stat.mean, top = c;
  }
  return top;
}

ResultsTable build_table(const std::vector<RunRecord>& runs) {
  ResultsTable t;
  std::map<std::string, std::map<std::string, std::vector<double>>> cum, train, fin, cum_step, fin_step;
  // Reference trials by problem and reference, keyed by (seed, trial) so runs sharing a seed count
  // them once.
  std::map<std::string, std::map<std::string, std::map<std::pair<std::uint64_t, int>, PolicyOutcome>>> refs;
  std::set<std::string> approaches;
  const auto take = [&](const std::string& p, const std::string& column, const PolicyOutcome& o) {
    cum[p][column].push_back(o.cumulative);
    train[p][column].push_back(o.training);
    fin[p][column].push_back(o.final_reward);
    cum_step[p][column].push_back(o.cumulative_per_step);
    fin_step[p][column].push_back(o.final_per_step);
  };
  for (const RunRecord& r : runs) {
    const std::string p = r.problem();
    if (std::find(t.problems.begin(), t.problems.end(), p) == t.problems.end()) t.problems.push_back(p);
    approaches.insert(r.column());
    for (const TrialOutcome& o : r.complete) {
      take(p, r.column(), o);
      for (const auto& [key, ref] : o.references) refs[p][key][{r.seed, o.trial}] = ref;
    }
    for (const std::string& m : r.missing()) t.notes.push_back(fmt::format("{} ({} on {}): {}", r.dir.string(), ResultsTable::heading(r.column()), p, m));
  }
  // The paper's order, each approach's variants after it; then other approaches by name; then the
  // references some problem has.
  const auto approach_of = [](const std::string& column) { return column.substr(0, column.find('|')); };
  for (const auto& [key, name] : kPaperColumns)
    for (const std::string& a : approaches)
      if (approach_of(a) == key) t.columns.push_back(a);
  for (const std::string& a : approaches)
    if (std::none_of(kPaperColumns.begin(), kPaperColumns.end(), [&](const auto& c) { return c.first == approach_of(a); }))
      t.columns.push_back(a);
  for (const std::string& key : reference_keys())
    if (std::any_of(refs.begin(), refs.end(), [&](const auto& problem) { return problem.second.count(key) > 0; })) t.columns.push_back(key);
  for (const auto& [p, by_key] : refs)
    for (const auto& [key, trials] : by_key)
      for (const auto& [k, o] : trials) take(p, key, o);
  for (const std::string& p : t.problems) {
    for (const auto& [a, v] : cum[p])
      if (const TableCell c = cell_of(v); c.present) t.cumulative[p][a] = c;
    for (const auto& [a, v] : train[p]) t.training[p][a] = cell_of(v);
    for (const auto& [a, v] : fin[p]) t.final_reward[p][a] = cell_of(v);
    for (const auto& [a, v] : cum_step[p])
      if (const TableCell c = cell_of(v); c.present) t.cumulative_per_step[p][a] = c;
    for (const auto& [a, v] : fin_step[p])
      if (const TableCell c = cell_of(v); c.present) t.final_per_step[p][a] = c;
  }
  return t;
}

/// How one output format writes the table's lines: the start of a problem's first line (name, trial
/// counts) and of each later one (the line's label: "training reward", "final"), a cell (the statistic, whether it is the line's best), a missing
/// cell, the end of a line.
struct LineFormat {
  std::function<std::string(const std::string& problem, const std::string& trials)> first;
  std::function<std::string(const std::string& problem, const std::string& label)> next;
  std::function<std::string(const MeanCi& m, bool best)> cell;
  std::string missing, end;
};

std::string ResultsTable::lines(const LineFormat& f) const {
  using Metric = std::map<std::string, std::map<std::string, TableCell>>;
  const std::vector<std::pair<const Metric*, std::string>> metrics = {{&cumulative, "cumulative"},
                                                                      {&training, "training reward"},
                                                                      {&final_reward, "final"},
                                                                      {&cumulative_per_step, "cumulative per step"},
                                                                      {&final_per_step, "final per step"}};
  std::string out;
  const std::map<std::string, TableCell> none;
  const auto line_of = [&](const Metric& metric, const std::string& p) -> const std::map<std::string, TableCell>& {
    const auto it = metric.find(p);
    return it == metric.end() ? none : it->second;
  };
  for (const std::string& p : problems)
    for (const auto& [metric, label] : metrics) {
      const auto& line = line_of(*metric, p);
      // The per-step lines only where some run recorded the rate (run directories written without it have none).
      const bool optional = metric == &cumulative_per_step || metric == &final_per_step;
      if (optional && std::none_of(line.begin(), line.end(), [](const auto& c) { return c.second.present; })) continue;
      const std::string top = best(line, columns);
      // Every complete trial has a final reward: the trial counts come from that line.
      out += metric == &cumulative ? f.first(p, trial_counts(line_of(final_reward, p), columns)) : f.next(p, label);
      for (const auto& c : columns) {
        const auto cell = line.find(c);
        out += cell == line.end() || !cell->second.present ? f.missing : f.cell(cell->second.stat, c == top);
      }
      out += f.end;
    }
  return out;
}

std::string ResultsTable::markdown() const {
  std::string out = "| problem | trials | reward |";
  std::string rule = "|---|---|---|";
  for (const auto& c : columns) {
    out += " " + heading(c) + " |";
    rule += "---:|";
  }
  out += "\n" + rule + "\n";
  out += lines({[](const std::string& p, const std::string& n) { return fmt::format("| {} | {} | cumulative |", p, n); },
                [](const std::string&, const std::string& label) { return fmt::format("| | | {} |", label); },
                [](const MeanCi& m, bool top) { return top ? " **" + format_mean_ci(m) + "** |" : " " + format_mean_ci(m) + " |"; },
                " — |", "\n"});
  out += "\n" + std::string(kTableFootnote) + "\n";
  if (!notes.empty()) {
    out += "\nNot finished:\n\n";
    for (const auto& n : notes) out += "- " + n + "\n";
  }
  return out;
}

std::string ResultsTable::csv() const {
  std::string out = "problem,reward";
  for (const auto& c : columns) out += fmt::format(",{0}_mean,{0}_ci95,{0}_trials", c);
  out += "\n";
  out += lines({[](const std::string& p, const std::string&) { return p + ",cumulative"; },
                [](const std::string& p, const std::string& label) { return p + "," + label; },
                [](const MeanCi& m, bool) { return fmt::format(",{},{},{}", m.mean, m.ci95, m.n); }, ",,,0", "\n"});
  return out;
}

std::string ResultsTable::latex() const {
  const auto tex = [](std::string s) {
    std::string o;
    for (char c : s) {
      if (c == '_' || c == '&' || c == '%' || c == '#') o += '\\';
      o += c;
    }
    return o;
  };
  std::string out = "% ppi report: Table 1 (needs \\usepackage{booktabs})\n\\begin{tabular}{llr";
  for (std::size_t i = 0; i < columns.size(); ++i) out += "r";
  out += "}\n\\toprule\nproblem & trials & reward";
  for (const auto& c : columns) out += " & " + tex(heading(c));
  out += " \\\\\n\\midrule\n";
  out += lines({[&](const std::string& p, const std::string& n) { return fmt::format("{} & {} & cumulative", tex(p), tex(n)); },
                [](const std::string&, const std::string& label) { return " & & " + label; },
                [](const MeanCi& m, bool top) {
                  const std::string body = format_mean_ci(m, " \\pm ");
                  return top ? " & $\\mathbf{" + body + "}$" : " & $" + body + "$";
                },
                " & --", " \\\\\n"});
  out += "\\bottomrule\n\\end{tabular}\n";
  return out;
}

std::string ResultsTable::html() const {
  std::string out = "<table>\n<thead><tr><th>problem</th><th>trials</th><th>reward</th>";
  for (const auto& c : columns) out += "<th>" + text::html_escaped(heading(c)) + "</th>";
  out += "</tr></thead>\n<tbody>\n";
  out += lines({[](const std::string& p, const std::string& n) {
                  return fmt::format("<tr class=\"first\"><td>{}</td><td>{}</td><td>cumulative</td>", text::html_escaped(p), text::html_escaped(n));
                },
                [](const std::string&, const std::string& label) {
                  return "<tr><td></td><td></td><td>" + text::html_escaped(label) + "</td>";
                },
                [](const MeanCi& m, bool top) {
                  const std::string shown = text::html_escaped(format_mean_ci(m));
                  return top ? "<td><b>" + shown + "</b></td>" : "<td>" + shown + "</td>";
                },
                "<td>—</td>", "</tr>\n"});
  out += "</tbody>\n</table>\n";
  return out;
}

}  // namespace ppi::report
