#pragma once
// The paper's Table 1 from any mix of run directories: a row per problem (two lines: cumulative and
// final reward), a column per approach in the paper's order (iPOMDP, App. 1, App. 2, App. 3, EM,
// then any other approach), then the random and true-model policies; mean ± 95% CI over trials
// (Student's t), the best approach of each line in bold (the references are not ranked). Runs of
// the same problem and approach pool their complete trials; the reference policies' trials are
// pooled by (seed, trial), so runs that share a seed do not count them twice.
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "engine/experiment.hpp"
#include "report/run_reader.hpp"

namespace ppi::report {

/// One cell: the statistic over the trials, or no trials.
struct TableCell {
  MeanCi stat;
  bool present = false;
};

struct ResultsTable {
  std::vector<std::string> problems;  ///< in the order first seen
  std::vector<std::string> columns;   ///< approach keys, then "random", "true_model"
  /// [problem][column]: cumulative and final reward.
  std::map<std::string, std::map<std::string, TableCell>> cumulative, final_reward;
  std::vector<std::string> notes;  ///< what did not finish, per run

  /// The column's heading: "iPOMDP", "App. 1", …, "random", "true model".
  static std::string heading(const std::string& column);
  /// Whether the column is a reference policy (not ranked).
  static bool reference(const std::string& column);
  /// The best approach column of a line ("" when none has trials).
  static std::string best(const std::map<std::string, TableCell>& line, const std::vector<std::string>& columns);

  std::string markdown() const;
  std::string csv() const;
  std::string latex() const;
  std::string html() const;

 private:
  std::string lines(const struct LineFormat& format) const;
};

ResultsTable build_table(const std::vector<RunRecord>& runs);

/// "-3291 ± 738", "3.46 ± 1.85": three significant digits of the larger of the mean and the CI,
/// both to the same place (the mean alone with one trial); `pm` separates them.
std::string format_mean_ci(const MeanCi& m, std::string_view pm = " ± ");

}  // namespace ppi::report
