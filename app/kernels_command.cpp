// `ppi kernels [NAME...]`: every registry entry (or those named) with its signature, parameters
// and doc; --json for scripts, --markdown for the reference section of docs/language.md.
#include <fmt/format.h>

#include <algorithm>
#include <iostream>

#include "app/command.hpp"
#include "lang/diagnostics.hpp"
#include "runtime/diagnostic.hpp"
#include "engine/registry.hpp"

namespace ppi::cli {

Action add_kernels_command(CLI::App& app, const GlobalOptions& g) {
  auto flags = std::make_shared<SpecFlags>();
  auto names = std::make_shared<std::vector<std::string>>();
  auto markdown = std::make_shared<bool>(false);
  app.add_option("names", *names, "Only these entries (any kind)");
  add_spec_flags(app, *flags, false);
  app.add_flag("--markdown", *markdown, "Print the markdown reference (the generated section of docs/language.md)");
  return [flags, names, markdown, &g] {
    const auto registry = load_registry(*flags);
    for (const std::string& n : *names) {
      if (!registry->find_any(n).empty()) continue;
      std::vector<std::string_view> all;
      for (const Entry* e : registry->all()) all.push_back(e->name);
      const auto near = lang::closest_match(n, all);
      throw UsageError(fmt::format("no registry entry is named '{}'{}", n, near ? fmt::format("; did you mean '{}'?", *near) : ""));
    }
    if (g.json) {
      emit_json(registry_json(*registry, *names));
      return kExitOk;
    }
    if (g.quiet) return kExitOk;
    std::cout << (*markdown ? registry_markdown(*registry) : registry_text(*registry, *names)) << std::flush;
    return kExitOk;
  };
}

}  // namespace ppi::cli
