// A program of one's own that links ppi and registers the custom kernel at start-up (the
// compiled-in route; the plugin route is plugin.cpp, used as `ppi infer --plugin`). It does what
// `ppi infer` does, through the same library calls: compile the spec against the extended
// registry, run the spec's experiment (the world-model prior's kernel is sticky_gibbs, found in
// the registry like any built-in), and write the run directory.
//
//   ppi_sticky SPEC [OUT_DIR] [PROBLEM_DIR]
#include <fmt/format.h>

#include <iostream>

#include "engine/experiment.hpp"
#include "engine/registry.hpp"
#include "engine/run_directory.hpp"
#include "report/report.hpp"
#include "lang/lower.hpp"
#include "sticky_dirichlet.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: ppi_sticky SPEC [OUT_DIR] [PROBLEM_DIR]\n";
    return 2;
  }
  try {
    ppi::Registry registry = ppi::make_registry();  // the built-ins
    sticky::register_sticky_dirichlet(registry);     // + ours, through the same API

    ppi::lang::CompileOptions options;
    if (argc > 3) options.check.search_path = {argv[3]};
    const ppi::lang::Compilation c = ppi::lang::compile_file(argv[1], registry, options);
    std::cerr << ppi::lang::render(c.sources, c.diagnostics);
    if (!c.ok()) return 2;
    std::cout << c.program->to_text();

    const ppi::RunPlan plan = ppi::bind_run(*c.graph, *c.program, registry);  // the world, protocol and planners, once
    ppi::RunInfo info = ppi::describe_run(plan);
    info.spec_path = argv[1];
    const std::string dir = argc > 2 ? argv[2] : "sticky-run";
    const ppi::ExperimentResult result = ppi::run_to_directory(plan, dir, info, {}, /*force=*/true);
    std::cout << ppi::report::write_report({dir}, dir, {.latex = false, .plots = false}).table.markdown();
    std::size_t updates = 0;
    for (const auto& t : result.trials) updates += t.updates.size();
    return updates > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "ppi_sticky: " << e.what() << "\n";
    return 1;
  }
}
