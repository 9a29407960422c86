#pragma once
// Learning curves: test return against interactions, one line per approach with a shaded 95%
// confidence band over trials, the reference policies as horizontal lines and the iteration where
// the expert's demonstrations stop marked (the paper's Figure 3 layout).
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "report/gnuplot.hpp"
#include "report/run_reader.hpp"

namespace ppi::report {

/// What a learning curve shows of the test episodes after each update.
enum class CurveMeasure {
  episode_return,  ///< the mean undiscounted return of an episode
  per_step,        ///< the mean of each episode's return over its length (the authors' plotting code)
};

/// One approach's curve on one problem, pooled over the trials of every run given.
struct CurveSeries {
  std::string approach;
  std::vector<double> x;     ///< the mean interaction count of the trials at this update
  std::vector<double> mean;  ///< the mean over trials of the update's mean test return (or reward per step)
  std::vector<double> low, high;  ///< the 95% band over trials (= mean with one trial)
  std::vector<int> trials;
};

/// Aggregates the curves.csv rows of `runs` (one problem and approach) by update index; rows
/// without the measure (a run directory written before ppi recorded the reward per step) are left out.
CurveSeries aggregate_curve(const std::string& approach, const std::vector<const RunRecord*>& runs,
                            CurveMeasure measure = CurveMeasure::episode_return);

/// What else goes on a problem's picture.
struct CurveReferences {
  long long iterations = 0;      ///< the x range
  double expert_until = -1;      ///< < 0: no expert cutoff to mark
  /// The references' mean final test return (in the curves' measure), by key (reference_keys()):
  /// a horizontal line each.
  std::map<std::string, double> finals;
  CurveMeasure measure = CurveMeasure::episode_return;
};

/// A problem's name short enough for a picture's title: a call whose arguments would run past the
/// frame is written NAME(...) (the table and the caption name it in full).
std::string title_name(const std::string& problem);

/// The gnuplot job of one problem's picture (data files c0.csv, c1.csv, …).
PlotJob curves_plot(const std::string& problem, const std::vector<CurveSeries>& series, const CurveReferences& refs);

}  // namespace ppi::report
