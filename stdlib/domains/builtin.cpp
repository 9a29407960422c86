#include "stdlib/domains/builtin.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>
#include <functional>
#include <map>

#include "runtime/diagnostic.hpp"
#include "stdlib/domains/beach.hpp"
#include "stdlib/domains/follow.hpp"
#include "stdlib/domains/gridworld.hpp"
#include "stdlib/domains/hallway.hpp"
#include "stdlib/domains/image_search.hpp"
#include "stdlib/domains/multicolored_gridworld.hpp"
#include "stdlib/domains/network.hpp"
#include "stdlib/domains/rocksample.hpp"
#include "stdlib/domains/shuttle.hpp"
#include "stdlib/domains/tag.hpp"
#include "stdlib/domains/tiger.hpp"

namespace ppi::domains {
namespace {

/// Parameter values after parsing and checking, defaults filled in.
class Args {
 public:
  explicit Args(std::map<std::string, std::string> values) : values_(std::move(values)) {}
  const std::string& word(const std::string& name) const { return values_.at(name); }
  int integer(const std::string& name) const { return std::stoi(values_.at(name)); }

 private:
  std::map<std::string, std::string> values_;
};

struct Entry {
  BuiltinInfo info;
  std::function<Pomdp(const Args&)> make;
};

// The state limit keeps rocksample within memory (T and O hold about 2·S entries per action).
constexpr long long kMaxRockSampleStates = (1LL << 18) + 1;

std::string rocksample_constraint(int n, int k) {
  if (k >= n * n) return fmt::format("rocksample: k = {} rocks do not fit on {} cells", k, n * n);
  if (static_cast<long long>(n) * n * (1LL << k) + 1 > kMaxRockSampleStates)
    return fmt::format("rocksample({}, {}) would have {} states; the limit is {}", n, k,
                       static_cast<long long>(n) * n * (1LL << k) + 1, kMaxRockSampleStates);
  return "";
}

const std::vector<Entry>& entries() {
  static const std::vector<Entry> table = {
      {{"tiger", "listen or open a door",
        "Kaelbling, Littman & Cassandra 1998; equals tiger.95.POMDP", {}},
       [](const Args&) { return tiger(); }},
      {{"network", "keep a loaded network up, reboot when it crashes",
        "Littman's network monitoring problem (MLL 1996); equals network.POMDP", {}},
       [](const Args&) { return network(); }},
      {{"shuttle", "shuttle between two space stations",
        "Chrisman, AAAI 1992; equals shuttle.95.POMDP", {}},
       [](const Args&) { return shuttle(); }},
      {{"gridworld", "5x5 grid with an obstacle and noisy moves; adjacent walls observed",
        "Doshi-Velez et al. NIPS 2010 adapted gridworld, from Finale Doshi-Velez's gridworld.mat",
        {{"variant", "terminal26: absorbing terminal after the goal (the paper's 26 states); matlab25: the .mat",
          "terminal26", {"terminal26", "matlab25"}}}},
       [](const Args& a) {
         return gridworld(a.word("variant") == "matlab25" ? GridworldVariant::kMatlab25 : GridworldVariant::kTerminal26);
       }},
      {{"multicolored-gridworld", "5x5 grid; adjacent walls observed with a colour irrelevant to planning",
        "Doshi-Velez et al. NIPS 2010 Fig. 2, from Finale Doshi-Velez's robotColoredGridWorld.m",
        {{"size", "side of the grid (the paper: 5; Finale's stored model: 10)", "5", {}, 5, 10},
         {"colours", "what the colour depends on: the cell, the action taken, or nothing (random)", "cell",
          {"cell", "action", "random"}}}},
       [](const Args& a) {
         const std::string& c = a.word("colours");
         return multicolored_gridworld(a.integer("size"), c == "action"   ? ColourMode::kAction
                                                          : c == "random" ? ColourMode::kRandom
                                                                          : ColourMode::kCell);
       }},
      {{"follow", "keep a moving person in view",
        "Doshi-Velez et al. NIPS 2010 adapted follow (after Ross et al. 2007), from follow.mat", {}},
       [](const Args&) { return follow(); }},
      {{"hallway", "find the goal in a corridor with alcoves",
        "Littman, Cassandra & Kaelbling 1995; hallway.POMDP up to its 6-decimal rounding", {}},
       [](const Args&) { return hallway(); }},
      {{"hallway2", "find the goal in a larger maze",
        "Littman, Cassandra & Kaelbling 1995; hallway2.POMDP up to its 6-decimal rounding", {}},
       [](const Args&) { return hallway2(); }},
      {{"beach", "keep a drifting beach ball in view",
        "Doshi-Velez et al. NIPS 2010, from Finale Doshi-Velez's beach.pomdp + proc_beach.m", {}},
       [](const Args&) { return beach(); }},
      {{"rocksample", "sample good rocks, exit east (n*n*2^k+1 states, 5+k actions)",
        "Smith & Simmons, UAI 2004; rocksample(4,4) equals RockSample_4_4.pomdp",
        {{"n", "side of the grid", "4", {}, 2, 20}, {"k", "number of rocks", "4", {}, 0, 17}}},
       [](const Args& a) {
         if (const std::string why = rocksample_constraint(a.integer("n"), a.integer("k")); !why.empty()) throw UsageError(why);
         return rocksample(a.integer("n"), a.integer("k"));
       }},
      {{"tag", "catch an opponent that runs away",
        "Pineau, Gordon & Thrun, IJCAI 2003, in the encoding of SARSOP's TagAvoid.pomdp",
        {{"variant", "rule: the opponent rule everywhere; sarsop: TagAvoid.pomdp exactly (4 irregular rows)",
          "rule", {"rule", "sarsop"}}}},
       [](const Args& a) { return tag(a.word("variant") == "sarsop" ? TagVariant::kSarsop : TagVariant::kRule); }},
      {{"image-search", "find a pixel with zoom and filters",
        "Doshi-Velez et al. NIPS 2010, from Finale Doshi-Velez's image_hard.mat", {}},
       [](const Args&) { return image_search(); }},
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

std::string trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return "";
  return std::string(s.substr(first, s.find_last_not_of(" \t") - first + 1));
}

template <class Range, class Name>
std::string hint(const std::string& wrong, const Range& candidates, Name name_of) {
  std::string best;
  std::size_t distance = std::string::npos;
  for (const auto& c : candidates)
    if (const std::size_t d = edit_distance(wrong, name_of(c)); d < distance) distance = d, best = name_of(c);
  return !best.empty() && distance <= 3 ? fmt::format("; did you mean '{}'?", best) : "";
}

/// Checks one value against its parameter and returns it in canonical form.
std::string check_value(const BuiltinInfo& info, const BuiltinParam& p, const std::string& value) {
  if (!p.choices.empty()) {
    if (std::find(p.choices.begin(), p.choices.end(), value) != p.choices.end()) return value;
    throw UsageError(fmt::format("{}: {} must be one of {}, not '{}'{}", info.name, p.name, fmt::join(p.choices, ", "),
                                 value, hint(value, p.choices, [](const std::string& c) { return c; })));
  }
  int v = 0;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
  if (ec != std::errc() || end != value.data() + value.size())
    throw UsageError(fmt::format("{}: {} must be a whole number, not '{}'", info.name, p.name, value));
  if (v < p.min || v > p.max)
    throw UsageError(fmt::format("{}: {} = {} is outside {}..{}", info.name, p.name, v, p.min, p.max));
  return std::to_string(v);
}

/// The built-in called `name`; ppi::UsageError (with a "did you mean" hint) when there is none.
const Entry& entry_of(const std::string& name) {
  for (const auto& e : entries())
    if (e.info.name == name) return e;
  throw UsageError(fmt::format("unknown built-in problem '{}'{}", name,
                               hint(name, entries(), [](const Entry& e) { return e.info.name; })));
}

/// Checks the argument list `a, b=c` of a `NAME(...)` against the entry: every value, in
/// canonical form (defaults are filled in by make_builtin).
std::map<std::string, std::string> parse_args(const BuiltinInfo& info, const std::string& arg_text) {
  std::map<std::string, std::string> values;
  std::vector<std::string> items;
  if (!trim(arg_text).empty()) {
    std::size_t from = 0;
    while (true) {
      const std::size_t comma = arg_text.find(',', from);
      items.push_back(trim(std::string_view(arg_text).substr(from, comma - from)));
      if (comma == std::string::npos) break;
      from = comma + 1;
    }
  }
  bool named_seen = false;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::string& item = items[i];
    if (item.empty()) throw UsageError(fmt::format("{}: empty parameter in '({})'", info.name, arg_text));
    const std::size_t eq = item.find('=');
    std::string name, value;
    if (eq == std::string::npos) {
      if (named_seen) throw UsageError(fmt::format("{}: a positional value follows a named one in '{}'", info.name, arg_text));
      if (i >= info.params.size())
        throw UsageError(fmt::format("{} takes {} parameter{}, got {}", info.name, info.params.size(),
                                     info.params.size() == 1 ? "" : "s", items.size()));
      name = info.params[i].name;
      value = item;
    } else {
      named_seen = true;
      name = trim(std::string_view(item).substr(0, eq));
      value = trim(std::string_view(item).substr(eq + 1));
    }
    const auto p = std::find_if(info.params.begin(), info.params.end(), [&](const BuiltinParam& q) { return q.name == name; });
    if (p == info.params.end()) {
      std::vector<std::string> names;
      for (const auto& q : info.params) names.push_back(q.name);
      const std::string takes = names.empty() ? "it takes none" : fmt::format("it takes {}", fmt::join(names, ", "));
      throw UsageError(fmt::format("{} has no parameter '{}' ({}){}", info.name, name, takes,
                                   hint(name, names, [](const std::string& q) { return q; })));
    }
    if (values.count(name)) throw UsageError(fmt::format("{}: {} is given twice", info.name, name));
    if (value.empty()) throw UsageError(fmt::format("{}: {} has no value", info.name, name));
    values[name] = check_value(info, *p, value);
  }
  return values;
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

std::string builtin_constraint_error(const std::string& name, const std::map<std::string, std::string>& values) {
  if (name == "rocksample" && values.count("n") && values.count("k"))
    return rocksample_constraint(std::stoi(values.at("n")), std::stoi(values.at("k")));
  return "";
}

Pomdp make_builtin(const std::string& text) {
  const std::string spec = trim(text);
  const std::size_t open = spec.find('(');
  const std::string name = trim(std::string_view(spec).substr(0, open));
  std::string arg_text;
  if (open != std::string::npos) {
    if (spec.back() != ')' || spec.find('(', open + 1) != std::string::npos ||
        spec.find(')') != spec.size() - 1)
      throw UsageError(fmt::format("malformed built-in '{}': expected NAME or NAME(PARAM=VALUE, ...)", spec));
    arg_text = spec.substr(open + 1, spec.size() - open - 2);
  }
  return make_builtin(name, parse_args(entry_of(name).info, arg_text));
}

Pomdp make_builtin(const std::string& name, std::map<std::string, std::string> values) {
  const Entry& e = entry_of(name);
  for (const auto& p : e.info.params) values.emplace(p.name, p.default_value);
  return e.make(Args(std::move(values)));
}

}  // namespace ppi::domains

namespace ppi::domains {

EpisodeEnd builtin_episode_end(const std::string& name, const Pomdp& pomdp, EpisodeEndRule rule) {
  EpisodeEnd end;
  if (rule == EpisodeEndRule::cap) return end;
  const auto index_of = [](const std::vector<std::string>& names, const std::string& n) {
    const auto it = std::find(names.begin(), names.end(), n);
    return it == names.end() ? -1 : static_cast<int>(it - names.begin());
  };
  if (name == "tiger") {
    // The task is the open with the tiger behind the other door; the wrong open resets the problem.
    if (rule == EpisodeEndRule::task) return EpisodeEnd::on_largest_reward(pomdp);
    for (const char* a : {"open-left", "open-right"})
      if (const int i = index_of(pomdp.action_names, a); i >= 0) end.actions.push_back(i);
  } else if (name == "gridworld" || name == "multicolored-gridworld" || name == "multicolored_gridworld") {
    end.reward = 50.0;
  } else if (name == "follow" || name == "tag") {
    end.reward = 10.0;
  } else if (name == "image-search" || name == "image_search") {
    end.reward = 500.0;
  } else if (name == "rocksample") {
    // The task is the exit east (+10 into st); an illegal move (−100) also ends in st, absorbing,
    // a failure the episode goes on from under the task rule.
    if (const int i = index_of(pomdp.state_names, "st"); i >= 0) {
      if (rule == EpisodeEndRule::task) end.arrivals.emplace_back(i, kRockSampleExitReward);
      else end.states.push_back(i);
    }
  } else if (name == "hallway" || name == "hallway2") {
    // The goal cells: the states that emit the observation "goal" under every action.
    const int goal = index_of(pomdp.observation_names, "goal");
    if (goal >= 0)
      for (int s = 0; s < pomdp.num_states(); ++s) {
        bool all = true;
        for (const auto& O : pomdp.O) all = all && O.coeff(s, goal) == 1.0;
        if (all) end.states.push_back(s);
      }
  }
  return end;
}

}  // namespace ppi::domains
