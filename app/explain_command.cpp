// `ppi explain SPEC`: the spec with every default filled in, printed as .ppl (lang::format_spec,
// so the output parses back and lowers to the same graph), followed by the inference program the
// runtime chose, as `//` comments.
#include <fmt/format.h>

#include <iostream>

#include "app/command.hpp"
#include "lang/ast_printer.hpp"
#include "lang/lower.hpp"
#include "engine/registry.hpp"

namespace ppi::cli {

namespace {

std::string commented(const std::string& text) {
  std::string out;
  std::size_t from = 0;
  while (from < text.size()) {
    const std::size_t nl = text.find('\n', from);
    const std::string line = text.substr(from, nl == std::string::npos ? std::string::npos : nl - from);
    out += line.empty() ? "//\n" : fmt::format("// {}\n", line);
    if (nl == std::string::npos) break;
    from = nl + 1;
  }
  return out;
}

}  // namespace

Action add_explain_command(CLI::App& app, const GlobalOptions& g) {
  auto flags = std::make_shared<SpecFlags>();
  auto sets = std::make_shared<std::vector<std::string>>();
  add_spec_flags(app, *flags);
  app.add_option("--set", *sets, "Override a setting as ppi infer does (BLOCK.NAME=VALUE), to see the spec it runs; repeatable")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  return [flags, sets, &g] {
    const auto registry = load_registry(*flags);
    const lang::Compilation c = compile_spec(*flags, *registry, /*quiet_diagnostics=*/false, /*sweep=*/false, *sets);
    if (!c.ok()) return kExitBadInput;
    const std::string spec_text = lang::format_spec(lang::to_ast(*c.checked));
    const std::vector<std::string> defaulted = c.checked->defaulted();
    if (g.json) {
      emit_json({{"spec", spec_text},
                 {"defaulted", defaulted},
                 {"graph", c.graph->to_json()},
                 {"program", c.program->to_json()}});
      return kExitOk;
    }
    std::string defaults;
    for (std::size_t i = 0; i < defaulted.size(); ++i) defaults += fmt::format("{}{}", i ? ", " : "", defaulted[i]);
    std::string out = fmt::format("// {}, every default filled in{}.\n", flags->spec,
                                  defaulted.empty() ? "" : fmt::format(" (statements it leaves out: {})", defaults));
    out += spec_text;
    out += "\n";
    out += commented(c.program->to_text(true));
    if (!g.quiet) std::cout << out << std::flush;
    return kExitOk;
  };
}

}  // namespace ppi::cli
