#pragma once
// Lowering: a checked spec becomes the factor graph of Fig. 1(b) (engine/factor_graph.hpp).
// Also the front end's driver, which reads like the pipeline (style habit 3):
//   parse -> check -> lower -> build the inference program,
// each stage returning its result or its diagnostics; a stage runs only when the one before it
// had no error.
#include <filesystem>
#include <optional>
#include <vector>

#include "lang/ast.hpp"
#include "lang/check.hpp"
#include "lang/diagnostics.hpp"
#include "lang/parser.hpp"
#include "lang/source.hpp"
#include "lang/sweep.hpp"
#include "engine/factor_graph.hpp"
#include "engine/inference_program.hpp"
#include "engine/registry.hpp"

namespace ppi::lang {

/// The factor graph of a checked spec. Variables: M always, π_e with a policy prior, D_a always,
/// D_e^{o,r} when the expert gives demonstrations, D_e^a when it does and a policy prior models
/// them. Factors: g_M and p(D | M) always; g_π, p(D_e^a | π_e) and f_M(π_e) when their parts exist.
FactorGraph lower(const CheckedSpec& spec, const Registry& registry);

struct CompileOptions {
  CheckOptions check;
  ParseOptions parse;
  /// Compile a spec with a `sweep` statement into its cells (ppi sweep, ppi check); otherwise the
  /// sweep statement is an error saying to run it with `ppi sweep`.
  bool sweep = false;
  /// Command-line settings (`--set BLOCK.NAME=VALUE`, lang/overrides.hpp), applied to the checked
  /// spec (to every cell of a sweep, after its setting axes) before it is lowered; a bad one is an
  /// error diagnostic that names it.
  std::vector<std::string> overrides;
};

/// One cell of a sweep, compiled (the setting axes applied).
struct CompiledCell {
  SweepCell cell;
  CheckedSpec checked;
  FactorGraph graph;
  InferenceProgram program;
};

/// Everything the stages produced, up to the first stage with an error.
struct Compilation {
  SourceManager sources;
  FileId root = kNoFile;
  std::optional<ast::Spec> ast;
  std::optional<CheckedSpec> checked;
  std::optional<FactorGraph> graph;
  std::optional<InferenceProgram> program;
  std::vector<Diagnostic> diagnostics;  ///< of every stage that ran (warnings included)
  /// A sweep (CompileOptions::sweep): every cell, when all of them compiled; `checked`, `graph` and
  /// `program` stay empty. A diagnostic of a cell has a note naming the cell; one that every cell
  /// shares is reported once.
  std::vector<CompiledCell> cells;
  bool is_sweep = false;  ///< the spec has a sweep statement
  bool ok() const { return program.has_value(); }
  bool sweep_ok() const { return is_sweep && !cells.empty() && error_count(diagnostics) == 0; }
};

/// Runs the pipeline on the file `path` (shown in diagnostics as written). Throws ppi::UsageError
/// only when the file cannot be read; every problem of the spec is a diagnostic.
Compilation compile_file(const std::filesystem::path& path, const Registry& registry, const CompileOptions& options = {});
/// The same on in-memory text registered as `name` (the name is also where includes resolve from).
Compilation compile_text(std::string name, std::string text, const Registry& registry, const CompileOptions& options = {});

}  // namespace ppi::lang
