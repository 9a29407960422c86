// ppi simulate: histories of a policy in a problem, as JSON Lines (runtime/history.hpp format).
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/command.hpp"
#include "inference/planning/planner.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/history.hpp"
#include "runtime/output.hpp"
#include "runtime/rng.hpp"
#include "runtime/simulator.hpp"
#include "stdlib/problem_source.hpp"

namespace ppi::cli {
namespace {

struct SimulateOptions {
  std::string problem;
  std::string policy = "random";
  std::string source = "agent";
  std::string data;  ///< the history file; empty: DIR/data.jsonl from the global --out
  int episodes = 100;
  int steps = 25;
};

/// A uniformly random policy.
class RandomController : public Controller {
 public:
  explicit RandomController(int actions) : actions_(actions) {}
  void reset(Rng&) override {}
  int act(Rng& rng) override { return std::min(static_cast<int>(uniform01(rng) * actions_), actions_ - 1); }
  void observe(int, int, Rng&) override {}

 private:
  int actions_;
};

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError(fmt::format("cannot open policy file '{}'", path));
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw UsageError(fmt::format("policy file '{}' is not valid JSON: {}", path, e.what()));
  }
}

}  // namespace

Action add_simulate_command(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<SimulateOptions>();
  app.add_option("problem", o->problem, "A .POMDP file or builtin:NAME (see 'ppi problems')")->required();
  app.add_option("--policy", o->policy, "'random' (uniform actions) or a policy.json written by 'ppi solve --out'")
      ->capture_default_str();
  app.add_option("--source", o->source, "Who the histories are tagged as: agent or expert")
      ->check(CLI::IsMember({"agent", "expert"}))
      ->capture_default_str();
  app.add_option("--data", o->data, "The history file to write (JSON Lines); default DIR/data.jsonl with --out DIR");
  add_simulation_flags(app, o->episodes, o->steps);

  return [o, &g] {
    std::filesystem::path file;
    if (!o->data.empty()) {
      file = o->data;
    } else if (!g.out_dir.empty()) {
      if (std::filesystem::path(g.out_dir).extension() == ".jsonl")
        throw UsageError(fmt::format("--out names a directory, not '{}': use --data FILE for the history file", g.out_dir));
      file = std::filesystem::path(g.out_dir) / "data.jsonl";
    } else {
      throw UsageError("nowhere to write the histories: give --data FILE (or --out DIR for DIR/data.jsonl)");
    }
    const Pomdp pomdp = load_problem(o->problem);
    std::function<std::unique_ptr<Controller>()> make;
    if (o->policy == "random") {
      make = [&pomdp] { return std::make_unique<RandomController>(pomdp.num_actions()); };
    } else {
      const LoadedPolicy loaded = load_policy(read_json_file(o->policy), o->policy);
      loaded.check_fits(pomdp);
      make = [loaded, &pomdp] { return loaded.make_controller(pomdp); };
    }
    const Source source = o->source == "expert" ? Source::expert : Source::agent;
    Dataset data;
    double total_reward = 0;
    for (int e = 0; e < o->episodes; ++e) {
      Rng rng = make_rng(g.seed, {static_cast<std::uint64_t>(e)});
      Simulator sim(pomdp, rng);  // draws s_1 ~ b0
      auto controller = make();
      controller->reset(rng);
      History h;
      h.source = source;
      h.steps.reserve(static_cast<std::size_t>(o->steps));
      for (int t = 0; t < o->steps; ++t) {
        const int a = controller->act(rng);
        const StepResult r = sim.step(a);
        controller->observe(a, r.observation, rng);
        h.steps.push_back({a, r.observation, r.reward});
        total_reward += r.reward;
      }
      data.histories.push_back(std::move(h));
    }
    std::ostringstream text;
    data.write_jsonl(text);
    write_file_atomic(file, text.str());
    const double mean_reward = data.num_steps() > 0 ? total_reward / data.num_steps() : 0.0;
    if (g.json) {
      emit_json({{"problem", o->problem},
                 {"policy", o->policy},
                 {"source", to_string(source)},
                 {"episodes", o->episodes},
                 {"steps", o->steps},
                 {"total_steps", data.num_steps()},
                 {"mean_reward_per_step", mean_reward},
                 {"seed", g.seed},
                 {"data", file.string()}});
    } else {
      say(g, fmt::format("simulated    {} episodes of {} steps of {} in {} ({} histories)\n", o->episodes, o->steps,
                         o->policy, o->problem, to_string(source)));
      say(g, fmt::format("reward       {:.4f} per step (undiscounted mean)\n", mean_reward));
      say(g, fmt::format("wrote        {}\n", file.string()));
    }
    return 0;
  };
}

}  // namespace ppi::cli
