#include <iostream>

#include "app/command.hpp"
#include "stdlib/cassandra.hpp"
#include "stdlib/problem_source.hpp"

namespace ppi::cli {

Action add_export_command(CLI::App& app, const GlobalOptions& /*g*/) {
  auto problem = std::make_shared<std::string>();
  app.add_option("problem", *problem, "A .POMDP file or builtin:NAME")->required();
  return [problem] {
    const Pomdp p = load_problem(*problem);
    write_cassandra(std::cout, p);
    return 0;
  };
}

}  // namespace ppi::cli
