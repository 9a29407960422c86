#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <optional>

#include "app/command.hpp"
#include "engine/registry.hpp"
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
  PbviOptions pbvi;  ///< PBVI's flags (also BPI's start on its own)
  BpiOptions bpi = default_bpi_options();
  BpiStart bpi_start = BpiStart::pbvi;
  bool act_plan = false;
  int episodes = 1000;
  int steps = 100;
};

/// The planner `--planner` names, through the registry: the flags the user gave that the entry
/// declares become the call's arguments (the rest keep the entry's defaults). BPI on its own also
/// takes its start (--start, and PBVI's flags for the policy graph it starts from).
std::shared_ptr<const Planner> solve_planner(const SolveOptions& o, const CLI::App& app, const Registry& registry) {
  const Entry* e = registry.find(EntryKind::planner, o.planner);
  if (!e) {
    std::string names;
    for (std::string_view n : registry.names(EntryKind::planner)) names += (names.empty() ? "" : ", ") + std::string(n);
    throw UsageError(fmt::format("--planner: no planner '{}' (registered: {})", o.planner, names));
  }
  const std::vector<std::pair<std::string, Value>> flags = {
      {"beliefs", Value::of_integer(o.pbvi.beliefs)},
      {"backups", Value::of_integer(o.pbvi.backups)},
      {"tolerance", Value::of_real(o.pbvi.tolerance)},
      {"expansion", Value::of_word(to_string(o.pbvi.expansion))},
      {"init", Value::of_word(to_string(o.pbvi.init))},
      {"prune", Value::of_real(o.pbvi.prune)},
      {"iterations", Value::of_integer(o.bpi.iterations)},
      {"nodes", Value::of_integer(o.bpi.max_nodes)}};
  std::vector<std::pair<std::string, Value>> args;
  for (const auto& [name, value] : flags)
    if (app.count("--" + name) > 0 && e->param(name)) args.emplace_back(name, value);
  std::shared_ptr<const Planner> planner = e->make_planner(complete_call(registry, EntryKind::planner, o.planner, args));
  if (const auto* bpi = dynamic_cast<const BpiPlanner*>(planner.get())) planner = std::make_shared<const BpiPlanner>(bpi->options(), o.bpi_start, o.pbvi);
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

Action add_solve_command(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<SolveOptions>();
  auto& pbvi = o->pbvi;
  auto& bpi = o->bpi;
  app.add_option("problem", o->problem, "A .POMDP file or builtin:NAME (see 'ppi problems')")->required();
  app.add_option("--planner", o->planner,
                 "Planner: pbvi (alpha vectors), bpi (finite-state controller), qmdp, or one a --plugin registers")
      ->capture_default_str();
  add_spec_flags(app, o->flags, false);
  app.add_option("--beliefs", pbvi.beliefs, "PBVI (also BPI's start): number of sampled beliefs")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  app.add_option("--backups", pbvi.backups, "PBVI (also BPI's start): number of backups (the first is the one-step reward)")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--tolerance", pbvi.tolerance,
                 "PBVI: stop when no belief's value changes by more than this (0: run every backup)")
      ->check(finite_non_negative())
      ->capture_default_str();
  app.add_option_function<std::string>(
         "--expansion", [o](const std::string& name) { o->pbvi.expansion = parse_belief_expansion(name); },
         "PBVI: how the belief set grows: farthest (successors >= 0.05 apart in L1, the farthest first) or ssea (Pineau et al. 2003)")
      ->check(CLI::IsMember(belief_expansion_names()))
      ->default_str(to_string(pbvi.expansion));
  app.add_option_function<std::string>(
         "--init", [o](const std::string& name) { o->pbvi.init = parse_pbvi_init(name); },
         "PBVI: start from the one-step rewards (reward: the value is the n-step value) or the blind policies' values "
         "(blind: the value is a lower bound on the optimal value)")
      ->check(CLI::IsMember(pbvi_init_names()))
      ->default_str(to_string(pbvi.init));
  app.add_option("--prune", pbvi.prune,
                 "PBVI: after each backup drop the vectors that cost at most this times max|alpha| at every belief (0: keep all)")
      ->check(finite_non_negative())
      ->capture_default_str();
  app.add_option_function<std::string>(
         "--act", [o](const std::string& how) { o->act_plan = how == "plan"; },
         "PBVI: how the simulated policy acts: greedy (the action of the best vector at every step) or plan (carry out the "
         "best vector's plan, choosing again when it runs out; as an expert optimal(..., act = plan))")
      ->check(CLI::IsMember({"greedy", "plan"}))
      ->default_str("greedy");
  app.add_option("--iterations", bpi.iterations, "BPI: improvement sweeps")->check(CLI::Range(0, 1000000))->capture_default_str();
  app.add_option("--nodes", bpi.max_nodes,
                 "BPI: node budget (of the policy graph it starts from, and for escaping local optima)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option_function<std::string>(
         "--start", [o](const std::string& s) { o->bpi_start = s == "blind" ? BpiStart::blind : BpiStart::pbvi; },
         "BPI: start from PBVI's policy graph (pbvi) or from one node repeating the best blind action (blind)")
      ->check(CLI::IsMember({"pbvi", "blind"}))
      ->default_str("pbvi");
  add_simulation_flags(app, o->episodes, o->steps);

  return [o, &g, &app] {
    const auto t0 = std::chrono::steady_clock::now();
    const std::unique_ptr<Registry> registry = load_registry(o->flags);
    const std::shared_ptr<const Planner> planner = solve_planner(*o, app, *registry);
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
