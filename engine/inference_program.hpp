#pragma once
// The inference program: from the factor graph's shape and the spec's `infer` choice, the
// ordered kernel applications that inference runs, phase by phase. The approach entry of the
// registry carries the program as a template (ApproachRules::phases); each step names its kernel
// directly or as a role of the world prior, the policy prior or the coupling on the graph, and
// every kernel name is then looked up in the registry: a user kernel registered under a new name
// is found exactly like a built-in one.
//
//   iPOMDP baseline  sweeps: [sample_world M | D_a, D_e^{o,r}]
//   approach #1      sweeps: [sample_world M | D]; per sample: [importance_plan w(M) | D_e^a, plan(M)]
//   approach #2      sweeps: [sample_world M | D], [beam_policy π_e | D_e^a];
//                    per sample: [weight_value w(M) | π_1..π_J, f_M(π_e)]
//   approach #3      pool: [sample_world M | D];
//                    sweeps: [gibbs_policy π_e | D_e^a, f_M(π_e; a_k)], [mh_world M | D, f_M(π_e; a_k)]
//   EM               fit: [baum_welch M | D]
//
// This step builds, validates, prints and explains programs; running them is the experiment
// driver's job.
#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "engine/factor_graph.hpp"
#include "engine/registry.hpp"

namespace ppi {

struct KernelApplication {
  int index = 0;                   ///< 1-based position in the whole program
  std::string kernel;              ///< registry kernel entry
  StepTarget updates = StepTarget::world;  ///< listed in the paper's notation: "M", "π_e", "w(M)"
  std::vector<std::string> given;  ///< "D_a", "D_e^{o,r}", "f_M(π_e; a_k)", ...
  std::string via;                 ///< "world-model prior ipomdp" (the entry whose role it is); "" when named
  std::string role;                ///< the role, when `via` is set
  std::string doc;                 ///< the kernel's one-line doc
};

struct ProgramPhase {
  std::string name;
  PhaseRepeat repeat = PhaseRepeat::sweeps;
  long long repeats = 1;  ///< sweeps, pool draws, recorded samples or restarts
  std::string when;       ///< "sweeps k = 1..1000: 500 burn-in, then 50 samples every 10"
  std::vector<KernelApplication> steps;
};

struct InferenceProgram {
  std::string approach;
  std::string paper;
  ResolvedCall settings;   ///< the approach's checked settings
  long long chains = 1;
  std::vector<ProgramPhase> phases;
  std::string temperature;  ///< "a_k: a = geometric(...); a_1 = 0.1, a_1000 = 10" ("" when untempered)
  std::vector<std::string> planners;
  std::string records;

  /// The readable listing (golden files tests/lang/golden/examples/*.program); with_docs adds the
  /// doc line of every kernel used.
  std::string to_text(bool with_docs = false) const;
  nlohmann::json to_json() const;
};

/// Why a program could not be built: a kernel a step needs is missing (the checker catches the
/// missing roles, so this means an entry names a kernel nobody registered).
struct ProgramError {
  std::string kernel;
  std::string role;
  EntryKind kind = EntryKind::kernel;
  std::string entry;
  std::string message;
};

struct ProgramBuild {
  std::optional<InferenceProgram> program;
  std::vector<ProgramError> errors;
  bool ok() const { return program.has_value(); }
};

ProgramBuild build_inference_program(const FactorGraph& graph, const Registry& registry);

}  // namespace ppi
