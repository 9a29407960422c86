#pragma once
// `ppi report`: from one or more run directories (any mix of problems and approaches), the files
// a researcher reads — table.md / table.csv (/ table.tex): Table 1; curves.png / curves.svg per
// problem (curves-PROBLEM.* when there are several): the learning curves; report.html: one
// self-contained page with the table, the plots (inline SVG) and every run's settings. `ppi infer`
// writes the same files into its run directory when it ends.
#include <filesystem>
#include <string>
#include <vector>

#include "report/learning_curves.hpp"
#include "report/results_table.hpp"
#include "report/run_reader.hpp"

namespace ppi::report {

struct ReportOptions {
  bool latex = false;  ///< also table.tex
  bool plots = true;   ///< false: no gnuplot (table and report.html only)
  CurveMeasure curves = CurveMeasure::episode_return;  ///< what the learning curves show
};

/// What write_report did.
struct ReportOutput {
  ResultsTable table;
  std::vector<std::filesystem::path> files;  ///< written, in order
  std::vector<std::string> warnings;         ///< e.g. gnuplot missing: the plots were skipped
};

/// Reads `dirs` and writes the report into `out`. Throws ppi::UsageError for a directory that is
/// not a run (the others are not read either: nothing is written).
ReportOutput write_report(const std::vector<std::filesystem::path>& dirs, const std::filesystem::path& out,
                          const ReportOptions& options);

/// The curves file stem of `problem` among `problems` ("curves" when it is the only one).
std::string curves_stem(const std::string& problem, const std::vector<std::string>& problems);

}  // namespace ppi::report
