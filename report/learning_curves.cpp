#include "report/learning_curves.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "engine/experiment.hpp"
#include "report/gnuplot.hpp"
#include "report/results_table.hpp"

namespace ppi::report {

CurveSeries aggregate_curve(const std::string& approach, const std::vector<const RunRecord*>& runs, CurveMeasure measure) {
  CurveSeries s;
  s.approach = approach;
  std::map<int, std::vector<double>> xs, ys;
  for (const RunRecord* r : runs)
    for (const CurvePoint& p : r->curves) {
      const double y = measure == CurveMeasure::per_step ? p.test_per_step : p.test_return;
      if (!std::isfinite(y)) continue;
      xs[p.update].push_back(static_cast<double>(p.n));
      ys[p.update].push_back(y);
    }
  for (const auto& [u, y] : ys) {
    const MeanCi m = MeanCi::of(y);
    const MeanCi x = MeanCi::of(xs[u]);
    s.x.push_back(x.mean);
    s.mean.push_back(m.mean);
    s.low.push_back(m.mean - (m.n > 1 ? m.ci95 : 0));
    s.high.push_back(m.mean + (m.n > 1 ? m.ci95 : 0));
    s.trials.push_back(m.n);
  }
  return s;
}

std::string title_name(const std::string& problem) {
  constexpr std::size_t kLongest = 48;
  const auto paren = problem.find('(');
  return problem.size() <= kLongest || paren == std::string::npos ? problem : problem.substr(0, paren) + "(...)";
}

namespace {

// The dashed line and label where the expert's demonstrations stop, drawn when inside the x range.
bool marks_expert_cutoff(const CurveReferences& refs) {
  return refs.expert_until >= 0 && (refs.iterations <= 0 || refs.expert_until < static_cast<double>(refs.iterations));
}

// The corner of the frame where the key hides the least: the one whose key-sized box holds the
// fewest points of the mean curves (their segments sampled), reference lines and the expert label,
// in the frame's own coordinates. Ties go in the order listed, bottom right first.
std::string key_corner(const std::vector<CurveSeries>& series, const CurveReferences& refs, double lo, double hi) {
  double x_lo = 0, x_hi = static_cast<double>(refs.iterations);
  if (refs.iterations <= 0) {
    x_lo = INFINITY, x_hi = -INFINITY;
    for (const CurveSeries& c : series)
      for (double x : c.x)
        if (std::isfinite(x)) x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x);
  }
  if (!std::isfinite(lo) || !std::isfinite(x_lo) || !(x_hi > x_lo) || !(hi > lo)) return "bottom right";
  std::vector<std::pair<double, double>> points;  // (x, y) in [0, 1]²
  const auto at = [&](double x, double y) { points.emplace_back((x - x_lo) / (x_hi - x_lo), (y - lo) / (hi - lo)); };
  constexpr int kSteps = 8;
  for (const CurveSeries& c : series)
    for (std::size_t k = 0; k < c.x.size(); ++k) {
      if (!std::isfinite(c.x[k]) || !std::isfinite(c.mean[k])) continue;
      at(c.x[k], c.mean[k]);
      if (k + 1 < c.x.size() && std::isfinite(c.x[k + 1]) && std::isfinite(c.mean[k + 1]))
        for (int j = 1; j < kSteps; ++j) {
          const double t = static_cast<double>(j) / kSteps;
          at(c.x[k] + t * (c.x[k + 1] - c.x[k]), c.mean[k] + t * (c.mean[k + 1] - c.mean[k]));
        }
    }
  constexpr int kAcross = 40;  // a horizontal line or label counts as this many points across the frame
  for (const auto& [key, value] : refs.finals)
    for (int j = 0; j <= kAcross; ++j) points.emplace_back(static_cast<double>(j) / kAcross, (value - lo) / (hi - lo));
  if (marks_expert_cutoff(refs)) {
    const double right = (refs.expert_until - x_lo) / (x_hi - x_lo);
    for (int j = 0; j <= kAcross; ++j) points.emplace_back(right - 0.35 * j / kAcross, 0.96);
  }
  // The key: about 40% of the width, a line per entry (curves and references) of ~4.5% of the height.
  const double width = 0.42, height = 0.06 + 0.045 * static_cast<double>(series.size() + refs.finals.size());
  struct Corner {
    const char* name;
    bool right, top;
  };
  constexpr Corner kCorners[] = {{"bottom right", true, false}, {"top left", false, true}, {"top right", true, true}, {"bottom left", false, false}};
  std::string best = kCorners[0].name;
  long best_count = std::numeric_limits<long>::max();
  for (const Corner& c : kCorners) {
    long count = 0;
    for (const auto& [x, y] : points) {
      const bool in_x = c.right ? x >= 1 - width : x <= width;
      const bool in_y = c.top ? y >= 1 - height : y <= height;
      count += in_x && in_y;
    }
    if (count < best_count) best = c.name, best_count = count;
  }
  return best;
}

}  // namespace

PlotJob curves_plot(const std::string& problem, const std::vector<CurveSeries>& series, const CurveReferences& refs) {
  PlotJob job;
  std::string cmd = "set datafile separator ','\n";
  const bool per_step = refs.measure == CurveMeasure::per_step;
  cmd += fmt::format("set title {}\n", gnuplot_quote(title_name(problem) + (per_step ? ": test reward per step during learning" : ": test return during learning")));
  cmd += "set xlabel 'interactions with the environment (agent steps)'\n";
  cmd += per_step ? "set ylabel 'test reward per step (episode return / its length)'\n" : "set ylabel 'test return per episode (undiscounted)'\n";
  cmd += "set grid lc rgb '#dddddd'\n";
  cmd += "set style fill transparent solid 0.18 noborder\n";
  if (refs.iterations > 0) cmd += fmt::format("set xrange [0:{}]\n", refs.iterations);
  // The y range follows the curves and the references, not the bands: with few trials Student's t
  // makes the bands many times wider than the differences a reader looks for. Bands are clipped at
  // the frame, so a band that touches it is known to go further.
  double lo = INFINITY, hi = -INFINITY;
  {
    const auto take = [&](double v) {
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    };
    for (const CurveSeries& c : series)
      for (std::size_t k = 0; k < c.mean.size(); ++k) take(c.mean[k]);
    for (const auto& [key, value] : refs.finals) take(value);
    if (std::isfinite(lo)) {
      // Padding in the data's own scale (hallway's rewards per step are hundredths): a third of the
      // span, at least a twentieth of the largest magnitude so that nearly flat values keep a band.
      const double pad = std::max(0.35 * (hi - lo), 0.05 * std::max(std::abs(lo), std::abs(hi)));
      if (pad == 0) lo -= 1, hi += 1;  // every value 0
      lo -= pad, hi += pad;
      cmd += fmt::format("set yrange [{}:{}]\n", lo, hi);
    }
  }
  cmd += fmt::format("set key {} opaque box\n", key_corner(series, refs, lo, hi));
  if (marks_expert_cutoff(refs)) {
    cmd += fmt::format("set arrow 1 from {0}, graph 0 to {0}, graph 1 nohead dt 2 lc rgb '#555555'\n", refs.expert_until);
    cmd += fmt::format("set label 1 'expert demonstrations stop' at {}, graph 0.96 offset -0.5,0 right tc rgb '#555555'\n",
                       refs.expert_until);
  }
  std::vector<std::string> plots;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const CurveSeries& s = series[i];
    const std::string file = fmt::format("c{}.csv", i);
    std::string data;
    for (std::size_t k = 0; k < s.x.size(); ++k)
      data += fmt::format("{},{},{},{},{}\n", data_field(s.x[k]), data_field(s.mean[k]), data_field(s.low[k]), data_field(s.high[k]), s.trials[k]);
    job.data.emplace_back(file, data);
    const std::string& colour = line_colour(i);
    plots.push_back(fmt::format("'{}' using 1:3:4 with filledcurves lc rgb '{}' notitle", file, colour));
    plots.push_back(fmt::format("'{}' using 1:2 with linespoints pt 7 ps 0.5 lc rgb '{}' title {}", file, colour,
                                gnuplot_quote(ResultsTable::heading(s.approach))));
  }
  // The references in reference_keys()'s order: random, the true model's plan, the expert.
  const std::map<std::string, std::string> style = {{"random", "dt 3 lc rgb '#888888' title 'random policy'"},
                                                    {"true_model", "dt 4 lc rgb '#222222' title 'true model plan'"},
                                                    {"expert", "dt 5 lc rgb '#8c510a' title 'expert'"}};
  for (const std::string& key : reference_keys())
    if (const auto it = refs.finals.find(key); it != refs.finals.end())
      plots.push_back(fmt::format("{} with lines {}", it->second, style.at(key)));
  cmd += plot_command(plots);
  job.commands = std::move(cmd);
  return job;
}

}  // namespace ppi::report
