#pragma once
// Sweeps: `sweep { environment = tiger, network; infer = ipomdp, joint; }` makes one spec a grid
// of experiments. expand_sweep turns the parsed spec into its cells — every combination of the
// axes' values, the first axis varying slowest — each an ordinary spec: the rest of the file with
// the cell's values put in place of the statements the axes name (or added when the file has
// none), and the setting axes (`pbvi.beliefs = 100, 500;`) as `--set` assignments. The values keep
// their spans, so the checker's errors on a cell point into the sweep statement.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "lang/ast.hpp"
#include "lang/diagnostics.hpp"

namespace ppi::lang {

/// At most this many cells in one sweep (a typo in a long list should not start 10^6 runs).
inline constexpr std::size_t kMaxSweepCells = 10000;

/// The statement keywords a sweep axis may name; any other axis is BLOCK.NAME (a setting).
inline constexpr std::string_view kSweepStatementAxes[] = {"environment", "expert", "world", "policy", "infer", "plan"};

/// One cell of a sweep.
struct SweepCell {
  struct Value {
    std::string axis;   ///< "environment", "pbvi.beliefs"
    std::string text;   ///< the value as .ppl source: "rocksample(n = 4, k = 4)"
    Span span;          ///< the value in the sweep statement
    bool setting = false;  ///< a BLOCK.NAME axis (applied as an override after checking)
    bool varies = true;    ///< the axis has more than one value (only those name the cell)
    /// This value's part of variant(): "" for the environment, an axis with one value, and an
    /// approach that appears once on its axis; an approach's settings ("burnin = 20") when it
    /// appears more than once; "axis=value" otherwise.
    std::string variant;
    /// "axis=text", the `--set` assignment of a setting axis's value.
    std::string assignment() const { return axis + "=" + text; }
  };
  std::vector<Value> values;  ///< one per axis, in the sweep's order
  std::string name;           ///< a directory name, unique in the sweep: "tiger-joint"
  ast::Spec spec;             ///< the spec with the statement axes' values in it, the sweep left out

  /// "environment = tiger, infer = joint".
  std::string label() const;
  /// The setting axes as `--set` assignments ("pbvi.beliefs=100"), in axis order.
  std::vector<std::string> overrides() const;
  /// What tells this cell from the others of its problem and approach in Table 1 (the values'
  /// `variant` parts: "burnin = 20, pbvi.beliefs=100"); empty when there is nothing else.
  std::string variant() const;
};

struct SweepExpansion {
  std::vector<SweepCell> cells;
  std::vector<Diagnostic> diagnostics;  ///< malformed axes; no cells when there is an error
  bool ok() const { return error_count(diagnostics) == 0; }
};

/// The spec's sweep statement (includes searched), or nullptr.
const ast::SweepDecl* find_sweep(const ast::Spec& spec);

/// The cells of `spec`'s sweep. Errors: a spec with two sweep statements, a sweep without axes, an
/// axis named twice, an axis that is neither a statement keyword of kSweepStatementAxes nor
/// BLOCK.NAME (whose block and name the override's own check judges, after checking), a value of the wrong form (`world`, `policy`, `plan` take a call; `infer` an
/// approach with named settings: `joint(burnin = 200)`), more than kMaxSweepCells cells.
SweepExpansion expand_sweep(const ast::Spec& spec);

}  // namespace ppi::lang
