#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "app/command.hpp"
#include "inference/mcmc_diagnostics.hpp"
#include "inference/planning/planner.hpp"
#include "report/sample_evaluation.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/evaluation.hpp"
#include "runtime/rng.hpp"
#include "stdlib/policy_graph_file.hpp"
#include "stdlib/problem_source.hpp"

namespace ppi::cli {
namespace {

std::string value_text(const std::optional<double>& v) { return v ? fmt::format("{:.2f}", *v) : "–"; }
nlohmann::json value_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

nlohmann::json number_json(double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); }

void print_sample_evaluation(const GlobalOptions& g, const std::string& dir, const std::string& problem,
                             const report::SampleEvaluation& e, const std::vector<report::ValueReweighting>& reweighted,
                             int policy_samples) {
  const report::SampleScore& h = e.samples[static_cast<std::size_t>(e.heaviest)];
  std::vector<double> policies;
  for (const auto& s : e.samples)
    if (s.policy_in_problem) policies.push_back(*s.policy_in_problem);
  std::sort(policies.begin(), policies.end());
  if (g.json) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& s : e.samples)
      rows.push_back({{"sample", s.sample}, {"log_weight", s.log_weight}, {"weight", s.weight}, {"world_states", s.world_states},
                      {"plan_in_model", value_json(s.plan_in_model)}, {"plan_in_problem", value_json(s.plan_in_problem)},
                      {"policy_in_problem", value_json(s.policy_in_problem)}});
    nlohmann::json j = {{"samples_dir", dir}, {"problem", problem}, {"samples", rows}, {"ess", e.ess},
                        {"heaviest", h.sample}, {"plans", e.plans}};
    if (e.heaviest_plan_rank > 0) j["heaviest_plan_rank"] = e.heaviest_plan_rank;
    j["weight_value_correlation"] = number_json(e.weight_value_correlation);
    if (!reweighted.empty()) {
      nlohmann::json r = nlohmann::json::array();
      for (const auto& x : reweighted)
        r.push_back({{"scale", x.scale}, {"log_weights", x.log_weights}, {"ess", x.ess},
                     {"heaviest", e.samples[static_cast<std::size_t>(x.heaviest)].sample},
                     {"heaviest_plan_rank", x.heaviest_plan_rank > 0 ? nlohmann::json(x.heaviest_plan_rank) : nlohmann::json(nullptr)},
                     {"weighted_plan_value", number_json(x.weighted_plan_value)},
                     {"weight_value_correlation", number_json(x.weight_value_correlation)}});
      j["policy_samples"] = policy_samples;
      j["reweighted"] = r;
    }
    emit_json(j);
    return;
  }
  std::vector<std::size_t> order(e.samples.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return e.samples[a].weight > e.samples[b].weight; });
  say(g, fmt::format("{} samples of {}, heaviest first; exact discounted values at the start belief\n\n", e.samples.size(), dir));
  say(g, fmt::format("{:>6}  {:>10}  {:>12}  {:>6}  {:>14}  {:>16}  {:>16}\n", "sample", "weight", "log weight", "states",
                     "plan in model", "plan in problem", "policy in problem"));
  for (std::size_t i : order) {
    const auto& s = e.samples[i];
    say(g, fmt::format("{:>6}  {:>10.3g}  {:>12.4g}  {:>6}  {:>14}  {:>16}  {:>16}\n", s.sample, s.weight, s.log_weight,
                       s.world_states >= 0 ? std::to_string(s.world_states) : "–", value_text(s.plan_in_model),
                       value_text(s.plan_in_problem), value_text(s.policy_in_problem)));
  }
  say(g, fmt::format("\nWeights' effective sample size: {:.2f} of {}.\n", e.ess, e.samples.size()));
  if (e.heaviest_plan_rank > 0)
    say(g, fmt::format("The heaviest sample, {} (weight {:.3g}): its plan is worth {} in {}, rank {} of the {} plans (1: the best).\n",
                       h.sample, h.weight, value_text(h.plan_in_problem), problem, e.heaviest_plan_rank, e.plans));
  if (!std::isnan(e.weight_value_correlation))
    say(g, fmt::format("Spearman's rank correlation of log weight and the plan's value in the problem: {:.2f}.\n",
                       e.weight_value_correlation));
  if (!policies.empty())
    say(g, fmt::format("The {} sampled controllers in the problem: median {:.2f}, from {:.2f} to {:.2f}.\n", policies.size(),
                       pooled_quantile({policies}, 0.5), policies.front(), policies.back()));
  if (reweighted.empty()) return;
  say(g, fmt::format("\nThe {} world models weighed again by the {} policy samples' values, log w(M) = log Σ_j exp(a·V(π_j | M)) "
                     "(Eq. 8 at scale a; the run's own weights are those at its scale times the temperature):\n\n",
                     reweighted.front().log_weights.size(), policy_samples));
  say(g, fmt::format("{:>8}  {:>8}  {:>8}  {:>26}  {:>20}  {:>8}\n", "scale a", "ESS", "heaviest", "its plan in problem (rank)",
                     "weighted plan value", "Spearman"));
  for (const auto& x : reweighted) {
    const auto& h = e.samples[static_cast<std::size_t>(x.heaviest)];
    const std::string plan = h.plan_in_problem ? fmt::format("{:.2f} ({})", *h.plan_in_problem, x.heaviest_plan_rank) : "–";
    say(g, fmt::format("{:>8.4g}  {:>8.2f}  {:>8}  {:>26}  {:>20}  {:>8}\n", x.scale, x.ess, h.sample, plan,
                       std::isnan(x.weighted_plan_value) ? "–" : fmt::format("{:.2f}", x.weighted_plan_value),
                       std::isnan(x.weight_value_correlation) ? "–" : fmt::format("{:.2f}", x.weight_value_correlation)));
  }
}

}  // namespace

Action add_evaluate_command(CLI::App& app, const GlobalOptions& g) {
  struct Options {
    std::string policy, problem;
    bool exact = false;
    int episodes = 1000, steps = 100;
    int start_node = 0;
    std::vector<double> value_scales;
  };
  auto o = std::make_shared<Options>();
  app.add_option("policy", o->policy,
                 "A policy file: JSON from 'ppi solve --out' (alpha vectors, FSC or QMDP), or a .pg policy graph "
                 "(pomdp-solve's format); or one update's samples directory (ppi infer --save-samples: "
                 "RUN/samples/trial-T/update-UU), whose plans and controllers are then evaluated exactly beside their weights")
      ->required();
  app.add_option("problem", o->problem, "A .POMDP file or builtin:NAME")->required();
  app.add_flag("--exact", o->exact, "Also evaluate exactly (finite-state controllers: the |N||S| linear system)");
  app.add_option("--start-node", o->start_node, "A .pg policy graph: the node to start in")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  add_simulation_flags(app, o->episodes, o->steps);
  app.add_option("--value-scales", o->value_scales,
                 "A samples directory of approach #2 or #3: also weigh its world models again by its policy samples' "
                 "values at each of these scales a, log w(M) = log Σ_j exp(a·V(π_j | M)) (Eq. 8; 0 weighs them "
                 "equally), and show what each weighting prefers")
      ->delimiter(',');
  return [o, &g] {
    for (double a : o->value_scales)
      if (!(std::isfinite(a) && a >= 0)) throw UsageError(fmt::format("--value-scales: {} is not a finite scale ≥ 0", a));
    if (std::filesystem::is_directory(o->policy)) {
      const report::SampleEvaluation e = report::evaluate_samples(o->policy, load_problem(o->problem));
      std::vector<report::ValueReweighting> reweighted;
      int policy_samples = 0;
      if (!o->value_scales.empty()) {
        const report::PolicyValues values = report::policy_values_in_models(o->policy, e);
        policy_samples = static_cast<int>(values.V.front().size());
        reweighted = report::reweigh_by_policy_values(e, values, o->value_scales);
      }
      print_sample_evaluation(g, o->policy, o->problem, e, reweighted, policy_samples);
      return 0;
    }
    if (!o->value_scales.empty())
      throw UsageError("--value-scales weighs the world models of a samples directory (ppi infer --save-samples), not a policy file");
    const bool pg = std::filesystem::path(o->policy).extension() == ".pg";
    std::optional<LoadedPolicy> loaded;
    std::optional<Pomdp> model;
    if (pg) {
      // A .pg file has no sizes of its own: the problem says how many observations a line holds.
      model = load_problem(o->problem);
      loaded = load_policy(
          read_policy_graph_file(o->policy, model->num_actions(), model->num_observations(), o->start_node).to_json(),
          o->policy);
    } else {
      std::ifstream in(o->policy);
      if (!in) throw UsageError(fmt::format("cannot open policy file '{}'", o->policy));
      nlohmann::json doc;
      try {
        doc = nlohmann::json::parse(in);
      } catch (const nlohmann::json::parse_error& e) {
        throw UsageError(fmt::format("{}: malformed JSON at byte {}", o->policy, e.byte));
      }
      loaded = load_policy(doc, o->policy);
      model = load_problem(o->problem);
    }
    const LoadedPolicy& policy = *loaded;
    const Pomdp& pomdp = *model;
    policy.check_fits(pomdp);
    if (o->exact && !policy.exact_value)
      throw UsageError(fmt::format("exact evaluation needs a finite-state controller; '{}' holds {}", o->policy, policy.kind));
    auto controller = policy.make_controller(pomdp);
    const SimulatedReturn sim = simulate_return(pomdp, *controller, o->episodes, o->steps, derive_seed(g.seed, {1}));
    nlohmann::json j = {{"policy", o->policy}, {"kind", policy.kind}, {"problem", o->problem}, {"simulated", simulated_json(sim)}};
    if (o->exact) j["exact"] = policy.exact_value(pomdp);
    if (g.json) {
      emit_json(j);
    } else {
      say(g, fmt::format("policy       {} ({})\n", o->policy, policy.kind));
      if (o->exact) say(g, fmt::format("exact        {:.6f} at the start belief\n", j["exact"].get<double>()));
      say(g, fmt::format("simulated    {:.4f} ± {:.4f} (95% CI, {} episodes of {} steps, discounted)\n", sim.mean,
                         sim.ci95, sim.episodes, sim.steps));
    }
    return 0;
  };
}

}  // namespace ppi::cli
