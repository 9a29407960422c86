#include <fmt/format.h>
#include <fmt/ranges.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <optional>

#include "app/command.hpp"
#include "engine/registry.hpp"
#include "lang/overrides.hpp"
#include "runtime/diagnostic.hpp"
#include "inference/planning/bpi.hpp"
#include "inference/planning/fsc_evaluation.hpp"
#include "inference/planning/plan_chain.hpp"
#include "inference/planning/planner.hpp"
#include "inference/planning/policy_graph.hpp"
#include "runtime/evaluation.hpp"
#include "runtime/output.hpp"
#include "runtime/rng.hpp"
#include "stdlib/policy_graph_file.hpp"
#include "stdlib/problem_source.hpp"
#include "runtime/timing.hpp"

namespace ppi::cli {
namespace {

struct SolveOptions {
  std::string problem;
  std::string planner = "pbvi";
  SpecFlags flags;  ///< --plugin: planners a plugin registers are solved the same way
  /// The planner flags given (`--beliefs 100` as beliefs → "100"): each a parameter of a planner entry.
  std::map<std::string, std::string> settings;
  BpiStart bpi_start = BpiStart::pbvi;
  bool act_plan = false;
  int episodes = 1000;
  int steps = 100;
};

/// The call of planner `name` with the given flags it declares as arguments (checked against its
/// parameters as a spec's values are); the rest keep the entry's defaults.
ResolvedCall planner_call(const SolveOptions& o, const std::string& name, const Registry& registry) {
  const Entry& e = registry.require(EntryKind::planner, name);
  std::vector<std::pair<std::string, Value>> args;
  for (const auto& [flag, text] : o.settings)
    if (const Param* p = e.param(flag)) args.emplace_back(flag, lang::parse_setting(*p, text, registry, "--" + flag));
  return complete_call(registry, EntryKind::planner, name, std::move(args));
}

/// The planner `--planner` names, through the registry. BPI on its own also takes its start
/// (--start, and pbvi's flags for the policy graph it starts from).
std::shared_ptr<const Planner> solve_planner(const SolveOptions& o, const Registry& registry) {
  if (!registry.find(EntryKind::planner, o.planner)) {
    std::string names;
    for (std::string_view n : registry.names(EntryKind::planner)) names += (names.empty() ? "" : ", ") + std::string(n);
    throw UsageError(fmt::format("--planner: no planner '{}' (registered: {})", o.planner, names));
  }
  const auto make = [&](const std::string& name) {
    return registry.require(EntryKind::planner, name).planner().make(planner_call(o, name, registry));
  };
  std::shared_ptr<const Planner> planner = make(o.planner);
  const auto* bpi = dynamic_cast<const BpiPlanner*>(planner.get());
  const bool pbvi_start = bpi && o.bpi_start == BpiStart::pbvi;  // pbvi's flags shape BPI's start
  const Entry& chosen = registry.require(EntryKind::planner, o.planner);
  for (const auto& [flag, text] : o.settings)
    if (!chosen.param(flag) && !(pbvi_start && registry.require(EntryKind::planner, "pbvi").param(flag))) {
      std::vector<std::string> names;
      for (const Param& p : chosen.params) names.push_back(p.name);
      throw UsageError(fmt::format("--{}: planner '{}' has no parameter '{}' (it has: {})", flag, o.planner, flag,
                                   names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, ", "))));
    }
  if (bpi) {
    const auto start = std::dynamic_pointer_cast<const PbviPlanner>(make("pbvi"));
    planner = std::make_shared<const BpiPlanner>(bpi->options(), o.bpi_start, start->options());
  }
  if (o.act_plan) {
    const auto* pbvi = dynamic_cast<const PbviPlanner*>(planner.get());
    if (!pbvi) throw UsageError(fmt::format("--act plan carries out PBVI's plans; planner '{}' has none", o.planner));
    planner = pbvi->carrying_out_plans();
  }
  return planner;
}

using timing::seconds_since;

std::string pbvi_value_label(int backups) {
  return fmt::format("V_Γ(b0), the value of the {}-backup vector set (a lower bound on the {}-step optimum, "
                     "not on the policy's return)",
                     backups, backups);
}

}  // namespace

nlohmann::json simulated_json(const SimulatedReturn& sim) {
  return {{"mean", sim.mean},
          {"ci95", sim.ci95},
          {"episodes", sim.episodes},
          {"steps", sim.steps},
          {"undiscounted_mean", sim.undiscounted_mean}};
}

void add_simulation_flags(CLI::App& app, int& episodes, int& steps) {
  app.add_option("--episodes", episodes, "Episodes to simulate the policy for")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();
  app.add_option("--steps", steps, "Steps per simulated episode")->check(CLI::Range(1, 100000000))->capture_default_str();
}

/// One flag per parameter name of the built-in planners (`--beliefs`, `--iterations`, ...), its
/// help and choices those of the entries that declare it; the value is checked against the chosen
/// planner's parameter when the command runs.
void add_planner_flags(CLI::App& app, const std::shared_ptr<SolveOptions>& o) {
  const Registry& registry = default_registry();
  std::map<std::string, std::vector<std::pair<std::string, const Param*>>> by_name;
  std::vector<std::string> order;
  for (std::string_view planner : registry.names(EntryKind::planner))
    for (const Param& p : registry.require(EntryKind::planner, std::string(planner)).params) {
      if (!by_name.count(p.name)) order.push_back(p.name);
      by_name[p.name].emplace_back(std::string(planner), &p);
    }
  for (const std::string& name : order) {
    std::string help;
    std::vector<std::string> choices;
    for (const auto& [planner, p] : by_name[name]) {
      const std::string start = planner == "pbvi" ? " (also BPI's start)" : "";
      help += fmt::format("{}{}{}: {}, {} (default {})", help.empty() ? "" : "; ", planner, start, p->doc, p->type_text(),
                          p->default_value ? format_value(*p->default_value) : "none");
      choices.insert(choices.end(), p->choices.begin(), p->choices.end());
    }
    CLI::Option* flag = app.add_option_function<std::string>(
        "--" + name, [o, name](const std::string& v) { o->settings[name] = v; }, help);
    flag->type_name(choices.empty() ? "VALUE" : "WORD");
    if (!choices.empty()) flag->check(CLI::IsMember(choices));
  }
}

Action add_solve_command(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<SolveOptions>();
  app.add_option("problem", o->problem, "A .POMDP file or builtin:NAME (see 'ppi problems')")->required();
  app.add_option("--planner", o->planner,
                 "Planner: pbvi (alpha vectors), bpi (finite-state controller), qmdp, or one a --plugin registers; the flags "
                 "below set the parameters of the planner chosen that it declares")
      ->capture_default_str();
  add_spec_flags(app, o->flags, false);
  add_planner_flags(app, o);
  app.add_option_function<std::string>(
         "--act", [o](const std::string& how) { o->act_plan = how == "plan"; },
         "PBVI: how the simulated policy acts: greedy (the action of the best vector at every step) or plan (carry out the "
         "best vector's plan, choosing again when it runs out; as an expert optimal(..., act = plan))")
      ->check(CLI::IsMember({"greedy", "plan"}))
      ->default_str("greedy");
  app.add_option_function<std::string>(
         "--start", [o](const std::string& s) { o->bpi_start = s == "blind" ? BpiStart::blind : BpiStart::pbvi; },
         "BPI: start from PBVI's policy graph (pbvi, with the pbvi flags) or from one node repeating the best blind action (blind)")
      ->check(CLI::IsMember({"pbvi", "blind"}))
      ->default_str("pbvi");
  add_simulation_flags(app, o->episodes, o->steps);

  return [o, &g] {
    const auto t0 = std::chrono::steady_clock::now();
    const std::unique_ptr<Registry> registry = load_registry(o->flags);
    const std::shared_ptr<const Planner> planner = solve_planner(*o, *registry);
    const auto* pbvi_planner = dynamic_cast<const PbviPlanner*>(planner.get());
    const Pomdp pomdp = load_problem(o->problem);
    const PlannedPolicy policy = planner->plan(pomdp, derive_seed(g.seed, {0}));
    const nlohmann::json start = policy.details.is_object() ? policy.details.value("start", nlohmann::json()) : nlohmann::json();

    // PBVI's policy graph: the controller written beside the vectors, with its exact value (the
    // value of a policy, so a lower bound on the optimal value, which V_Γ(b0) is not).
    const std::string value_kind = policy.value_kind;
    std::optional<PolicyGraph> graph;
    double graph_value = 0;
    if (policy.alpha_vectors) {
      graph = build_policy_graph(pomdp, *policy.alpha_vectors);
      graph_value = evaluate_deterministic({graph->action_of_node, graph->successor, 0}, pomdp).V.row(0).dot(pomdp.start);
    }

    auto controller = policy.make_controller();
    const SimulatedReturn sim = simulate_return(pomdp, *controller, o->episodes, o->steps, derive_seed(g.seed, {1}));
    const double seconds = seconds_since(t0);

    nlohmann::json j = {
        {"problem", o->problem},
        {"planner", policy.planner},
        {"states", pomdp.num_states()},
        {"actions", pomdp.num_actions()},
        {"observations", pomdp.num_observations()},
        {"discount", pomdp.discount},
        {"value", policy.value},
        {"value_kind", value_kind},
        {"simulated", simulated_json(sim)},
        {policy.size_unit, policy.size},
        {"iterations", policy.iterations},
        {"planner_seconds", policy.seconds},
        {"seconds", seconds},
        {"seed", g.seed},
    };
    if (policy.details.is_object()) j.update(policy.details);
    if (graph)
      j["controller"] = {{"nodes", graph->fsc.num_nodes()}, {"value", graph_value}, {"value_kind", "exact"}};
    std::vector<std::string> written;
    if (!g.out_dir.empty()) {
      const std::filesystem::path dir(g.out_dir);
      write_file_atomic(dir / "policy.json", policy.policy.dump(1) + "\n");
      written.push_back("policy.json");
      if (graph) {
        write_file_atomic(dir / "controller.json", graph->fsc.to_json().dump() + "\n");  // compact: η is N×Z×N
        write_file_atomic(dir / "controller.pg", to_policy_graph_text(graph->fsc, &pomdp));
        written.push_back("controller.json");
        written.push_back("controller.pg");
      }
      write_file_atomic(dir / "summary.json", j.dump(2) + "\n");
      written.push_back("summary.json");
    }
    if (g.json) {
      emit_json(j);
    } else {
      say(g, fmt::format("problem      {} ({} states, {} actions, {} observations, discount {})\n", o->problem,
                         pomdp.num_states(), pomdp.num_actions(), pomdp.num_observations(), pomdp.discount));
      say(g, fmt::format("planner      {}: {} iterations\n", policy.planner, policy.iterations));
      if (pbvi_planner) {
        if (pbvi_planner->options().init == PbviInit::blind)
          say(g, fmt::format("value        {:.4f} = V_Γ(b0), a lower bound on the optimal value (Γ_0 = the blind policies' values)\n",
                             policy.value));
        else
          say(g, fmt::format("value        {:.4f} = {}\n", policy.value, pbvi_value_label(policy.iterations)));
        say(g, fmt::format("controller   {:.4f} exact value of its policy graph ({} nodes; a lower bound on the "
                           "optimal value)\n",
                           graph_value, graph->fsc.num_nodes()));
      } else {
        const std::string start_kind = start.is_object() ? start.value("controller", "") : "";
        if (start_kind == "pbvi")
          say(g, fmt::format("start        {:.4f} exact value of PBVI's policy graph ({} vectors; {} of its {} nodes)\n",
                             start["value"].get<double>(), start["alpha_vectors"].get<int>(), start["nodes"].get<int>(),
                             start["graph_nodes"].get<int>()));
        else if (start_kind == "blind")
          say(g, "start        one node repeating the best blind action\n");
        say(g, fmt::format("value        {:.4f} at the start belief ({})\n", policy.value, policy.value_kind));
      }
      say(g, fmt::format("simulated    {:.4f} ± {:.4f} (95% CI, {} episodes of {} steps, discounted)\n", sim.mean,
                         sim.ci95, sim.episodes, sim.steps));
      say(g, fmt::format("policy       {} {}\n", policy.size, policy.size_unit));
      say(g, fmt::format("time         {:.3f} s planning, {:.3f} s total\n", policy.seconds, seconds));
      if (!written.empty()) {
        std::string files;
        for (const std::string& f : written) files += (files.empty() ? "" : ", ") + g.out_dir + "/" + f;
        say(g, fmt::format("wrote        {}\n", files));
      }
    }
    return 0;
  };
}

}  // namespace ppi::cli
