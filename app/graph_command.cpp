// `ppi graph SPEC [--dot]`: the factor graph of a spec (Fig. 1(b)), as text or Graphviz dot.
#include <iostream>

#include "app/command.hpp"
#include "lang/lower.hpp"
#include "engine/registry.hpp"

namespace ppi::cli {

Action add_graph_command(CLI::App& app, const GlobalOptions& g) {
  auto flags = std::make_shared<SpecFlags>();
  auto dot = std::make_shared<bool>(false);
  add_spec_flags(app, *flags);
  app.add_flag("--dot", *dot, "Print Graphviz dot (render with: ppi graph spec.ppl --dot | dot -Tsvg > graph.svg)");
  return [flags, dot, &g] {
    const auto registry = load_registry(*flags);
    const lang::Compilation c = compile_spec(*flags, *registry);
    if (!c.graph) return kExitBadInput;
    if (g.json)
      emit_json(c.graph->to_json());
    else if (!g.quiet)
      std::cout << (*dot ? c.graph->to_dot() : c.graph->to_text()) << std::flush;
    return c.ok() ? kExitOk : kExitBadInput;
  };
}

}  // namespace ppi::cli
