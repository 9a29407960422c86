#pragma once
// Pictures of episodes in a world that has one (a simulator's WorldSimulator::scenery, e.g. the
// snake's corridor): the run directory's paths/ files (engine/run_directory.hpp) read back, and
// the gnuplot job that draws the world's fixed lines, the path of the moving part's first point
// (the snake's head) and its pose at the episode's end, one colour per episode.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "report/gnuplot.hpp"

namespace ppi::report {

/// A 2-D point list (x, y).
using Points = std::vector<std::pair<double, double>>;

/// One recorded episode: its label and the pose at every step (step 0: before the first action).
struct EpisodePath {
  std::string label;
  std::vector<Points> poses;
};

/// The world's lines and the first test episode of the first and the last update recorded for the
/// run directory's lowest trial (nothing when the run recorded no paths). Throws UsageError for a
/// malformed file.
struct RecordedPaths {
  std::vector<Points> scenery;
  std::vector<EpisodePath> episodes;
};
std::optional<RecordedPaths> read_paths(const std::filesystem::path& run_dir);

/// The gnuplot job of a picture of `paths` (equal axes; data files w.csv, e*.csv).
PlotJob path_plot(const RecordedPaths& paths);

}  // namespace ppi::report
