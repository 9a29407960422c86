#include "stdlib/problem_source.hpp"

#include "stdlib/cassandra.hpp"
#include "stdlib/domains/builtin.hpp"

namespace ppi {

Pomdp load_problem(const std::string& source) {
  constexpr std::string_view prefix = "builtin:";
  if (source.starts_with(prefix)) return domains::make_builtin(source.substr(prefix.size()));
  return read_cassandra_file(source);
}

}  // namespace ppi
