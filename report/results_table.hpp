#pragma once
// The paper's Table 1 from any mix of run directories: a row per problem (three lines: the
// cumulative reward, the area under the test curve as in the paper; the training reward, the
// agent's training rewards summed; the final reward), a column per approach in the paper's order (iPOMDP, App. 1, App. 2, App. 3, EM,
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
  std::vector<std::string> columns;   ///< approach keys, then the references some problem has (reference_keys())
  /// [problem][column]: cumulative (area under the test curve), training and final reward; the
  /// cumulative and final reward per step (lines shown only where some run recorded them).
  std::map<std::string, std::map<std::string, TableCell>> cumulative, training, final_reward, cumulative_per_step, final_per_step;
  std::vector<std::string> notes;  ///< what did not finish, per run

  /// The column's heading: "iPOMDP", "App. 1", …, "random", "true model", "expert".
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

/// What the table's numbers are, in words (below table.md's table and report.html's).
inline constexpr std::string_view kTableFootnote =
    "Mean ± 95% CI over trials (Student's t); the best approach of each line in bold (the references "
    "are not ranked: random actions, the true model's plan, the expert). Cumulative reward, the paper's Table 1 column: the area under the test curve, the mean "
    "undiscounted test return summed over a trial's updates (a reference policy does not learn: its test mean times the "
    "trial's updates). Training reward: the agent's own rewards summed over its training interactions. Final reward: the "
    "mean undiscounted return of the test episodes after the last update. Per step: each test episode's return divided "
    "by its length, averaged over the test episodes; its cumulative line counts each update's rate for every interaction "
    "since the update before (the area under the per-step curve drawn over interactions). The design choices behind "
    "these numbers are listed in ppi's docs/choices.md.";

/// "-3291 ± 738", "3.46 ± 1.85": three significant digits of the larger of the mean and the CI,
/// both to the same place (the mean alone with one trial); `pm` separates them.
std::string format_mean_ci(const MeanCi& m, std::string_view pm = " ± ");

}  // namespace ppi::report
