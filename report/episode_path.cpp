#include "report/episode_path.hpp"

#include <fmt/format.h>

#include <map>
#include <regex>
#include <sstream>

#include "runtime/diagnostic.hpp"
#include "runtime/output.hpp"

namespace ppi::report {
namespace {

namespace fs = std::filesystem;

/// Rows `index, point, x, y` after a header, grouped by index (in order).
std::vector<Points> read_groups(const fs::path& file) {
  const auto text = read_file(file);
  if (!text) throw UsageError(fmt::format("cannot read {}", file.string()));
  std::istringstream in(*text);
  std::string line;
  std::getline(in, line);  // header
  std::map<long, Points> groups;
  for (int row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    long index = 0, point = 0;
    double x = 0, y = 0;
    if (std::sscanf(line.c_str(), "%ld,%ld,%lf,%lf", &index, &point, &x, &y) != 4)
      throw UsageError(fmt::format("{}:{}: expected 'index,point,x,y', not '{}'", file.string(), row, line));
    groups[index].emplace_back(x, y);
  }
  std::vector<Points> out;
  for (auto& [k, points] : groups) out.push_back(std::move(points));
  return out;
}

}  // namespace

std::optional<RecordedPaths> read_paths(const fs::path& run_dir) {
  const fs::path dir = run_dir / "paths";
  if (!fs::exists(dir / "scenery.csv")) return std::nullopt;
  // trial → update → file
  std::map<int, std::map<int, fs::path>> files;
  const std::regex name(R"(trial-(\d+)-update-(\d+)\.csv)");
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string f = entry.path().filename().string();
    if (std::regex_match(f, m, name)) files[std::stoi(m[1])][std::stoi(m[2])] = entry.path();
  }
  if (files.empty()) return std::nullopt;
  RecordedPaths out;
  out.scenery = read_groups(dir / "scenery.csv");
  const auto& [trial, updates] = *files.begin();
  const auto add = [&](int update, const fs::path& file) {
    out.episodes.push_back({fmt::format("trial {}, after update {}", trial, update), read_groups(file)});
  };
  add(updates.begin()->first, updates.begin()->second);
  if (updates.size() > 1) add(updates.rbegin()->first, updates.rbegin()->second);
  return out;
}

PlotJob path_plot(const RecordedPaths& paths) {
  PlotJob job;
  std::string cmd = "set datafile separator ','\nset title 'the first test episode'\nset size ratio -1\nset key inside left top Left reverse samplen 2\nunset border\n";
  cmd += "set xtics nomirror\nset ytics nomirror\n";
  std::vector<std::string> plots;
  std::string walls;
  for (const Points& line : paths.scenery) {
    for (const auto& [x, y] : line) walls += fmt::format("{},{}\n", x, y);
    walls += "\n";
  }
  job.data.emplace_back("w.csv", walls);
  plots.push_back("'w.csv' using 1:2 with lines lw 2 lc rgb '#444444' title 'walls'");
  for (std::size_t e = 0; e < paths.episodes.size(); ++e) {
    const EpisodePath& ep = paths.episodes[e];
    if (ep.poses.empty()) continue;
    std::string track, body;
    for (const Points& pose : ep.poses)
      if (!pose.empty()) track += fmt::format("{},{}\n", pose.front().first, pose.front().second);
    for (const auto& [x, y] : ep.poses.back()) body += fmt::format("{},{}\n", x, y);
    const std::string t = fmt::format("e{}.csv", e), b = fmt::format("e{}b.csv", e);
    job.data.emplace_back(t, track);
    job.data.emplace_back(b, body);
    const std::string& colour = line_colour(e);
    plots.push_back(fmt::format("'{}' using 1:2 with lines lw 1.5 lc rgb '{}' title {}", t, colour, gnuplot_quote(ep.label + ": the head's path")));
    plots.push_back(fmt::format("'{}' using 1:2 with linespoints lw 4 pt 7 ps 0.6 lc rgb '{}' title {}", b, colour,
                                gnuplot_quote(fmt::format("the body after {} steps", ep.poses.size() - 1))));
  }
  cmd += plot_command(plots);
  job.commands = std::move(cmd);
  return job;
}

}  // namespace ppi::report
