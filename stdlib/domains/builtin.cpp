#include "stdlib/domains/builtin.hpp"

#include <fmt/format.h>

#include <functional>

#include "runtime/diagnostic.hpp"
#include "stdlib/domains/tiger.hpp"

namespace ppi::domains {
namespace {

struct Entry {
  BuiltinInfo info;
  std::function<Pomdp()> make;
};

const std::vector<Entry>& entries() {
  static const std::vector<Entry> table = {
      {{"tiger", "2 states, 3 actions, 2 observations; listen or open a door",
        "Kaelbling, Littman & Cassandra 1998; equals tiger.95.POMDP"},
       [] { return tiger(); }},
  };
  return table;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

}  // namespace

const std::vector<BuiltinInfo>& builtin_problems() {
  static const std::vector<BuiltinInfo> infos = [] {
    std::vector<BuiltinInfo> v;
    for (const auto& e : entries()) v.push_back(e.info);
    return v;
  }();
  return infos;
}

Pomdp make_builtin(const std::string& name) {
  const Entry* closest = nullptr;
  std::size_t best = std::string::npos;
  for (const auto& e : entries()) {
    if (e.info.name == name) return e.make();
    const std::size_t d = edit_distance(name, e.info.name);
    if (d < best) best = d, closest = &e;
  }
  std::string msg = fmt::format("unknown built-in problem '{}'", name);
  if (closest && best <= 3) msg += fmt::format("; did you mean '{}'?", closest->info.name);
  throw UsageError(msg);
}

}  // namespace ppi::domains
