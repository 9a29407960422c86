// ppi posterior: the iPOMDP world-model or iFSC policy posterior of a history file, on several
// parallel chains, with samples, a per-sweep trace and an R-hat/ESS summary.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>

#include "app/command.hpp"
#include "engine/ipomdp_settings.hpp"
#include "engine/registry.hpp"
#include "lang/overrides.hpp"
#include "inference/chains.hpp"
#include "inference/mcmc_diagnostics.hpp"
#include "runtime/build_info.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/history.hpp"
#include "runtime/output.hpp"
#include "stdlib/cassandra.hpp"
#include "stdlib/problem_source.hpp"

namespace ppi::cli {
namespace {

/// `--split-merge` for the parameter split_merge.
std::string flag_name(std::string name) {
  std::replace(name.begin(), name.end(), '_', '-');
  return name;
}

struct PosteriorOptions {
  std::string kind;  ///< model | policy
  std::string data;
  std::string problem;
  int actions = 0;
  int observations = 0;
  int samples = 50;
  int burnin = 500;
  int thin = 10;
  int chains = 4;
  /// The world-model prior's flags given (`--split-merge 2` as split_merge → "2"): parameters of
  /// the ipomdp entry; `--initial-states` is also the policy chains' K0.
  std::map<std::string, std::string> world;
};

/// The ipomdp prior's call with the given flags as arguments, checked as a spec's values are
/// (ranges, then the entry's cross-parameter checks).
ResolvedCall ipomdp_call(const PosteriorOptions& o) {
  const Registry& registry = default_registry();
  const Entry& e = registry.require(EntryKind::world_prior, "ipomdp");
  std::vector<std::pair<std::string, Value>> args;
  for (const auto& [name, text] : o.world)
    args.emplace_back(name, lang::parse_setting(*e.param(name), text, registry, "--" + flag_name(name)));
  ResolvedCall call = complete_call(registry, EntryKind::world_prior, "ipomdp", std::move(args));
  if (e.validate)
    for (const Problem& p : e.validate(call)) throw UsageError(p.message);
  return call;
}

Dataset read_data(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError(fmt::format("cannot open history file '{}'", path));
  return Dataset::read_jsonl(in, path);
}

/// Every action and observation index in range, every reward in the reward set (model only).
void check_data(const Dataset& data, const std::string& path, const std::string& what, int actions, int observations,
                const RewardSymbolTable* rewards, bool expert_only) {
  for (std::size_t e = 0; e < data.histories.size(); ++e) {
    const History& h = data.histories[e];
    if (expert_only && h.source != Source::expert) continue;
    for (std::size_t t = 0; t < h.steps.size(); ++t) {
      const Step& s = h.steps[t];
      const auto where = fmt::format("{}: history {}, step {}", path, e + 1, t + 1);
      if (s.action < 0 || s.action >= actions)
        throw UsageError(fmt::format("{}: action {} is out of range for {} ({} actions, indices 0..{})", where, s.action,
                                     what, actions, actions - 1));
      if (s.observation < 0 || s.observation >= observations)
        throw UsageError(fmt::format("{}: observation {} is out of range for {} ({} observations, indices 0..{})",
                                     where, s.observation, what, observations, observations - 1));
      if (rewards && rewards->find(s.reward) < 0)
        throw UsageError(fmt::format("{}: reward {} is not one of the rewards of {}", where, s.reward, what));
    }
  }
}

nlohmann::json concentration_json(const Concentration& c) {
  if (!c.sampled) return {{"fixed", c.value}};
  return {{"prior", "gamma"}, {"shape", c.shape}, {"rate", c.rate}, {"initial", c.initial_value()}};
}

nlohmann::json sampler_json(const BeamSamplerOptions& s) {
  return {{"alpha0", concentration_json(s.alpha0)},
          {"gamma", concentration_json(s.gamma)},
          {"emission_prior", s.emission_prior},
          {"initial_states", s.initial_states},
          {"init_hyper_rounds", s.init_hyper_rounds},
          {"max_states", s.max_states},
          {"hyper_iterations", s.hyper_iterations}};
}

/// The trace of the retained draws only (the sweeps that produced a sample).
ChainDraws retained(const std::vector<ChainTrace>& traces, const RunSchedule& sch, const std::vector<double> ChainTrace::*field) {
  ChainDraws out;
  for (const auto& t : traces) {
    std::vector<double> x;
    for (int i = 0; i < t.size(); ++i) {
      const int sweep = t.sweep[static_cast<std::size_t>(i)];
      if (sweep > sch.burn_in && (sweep - sch.burn_in) % sch.thin == 0) x.push_back((t.*field)[static_cast<std::size_t>(i)]);
    }
    out.push_back(std::move(x));
  }
  return out;
}

}  // namespace

Action add_posterior_command(CLI::App& app, const GlobalOptions& g) {
  auto o = std::make_shared<PosteriorOptions>();
  app.add_option("kind", o->kind, "model (iPOMDP world model) or policy (iFSC policy prior, expert histories)")
      ->required()
      ->check(CLI::IsMember({"model", "policy"}));
  app.add_option("data", o->data, "History file (JSON Lines, as written by 'ppi simulate')")->required();
  app.add_option("--problem", o->problem, "A .POMDP file or builtin:NAME giving the sizes (and for model the reward set)");
  app.add_option("--actions", o->actions, "Number of actions (instead of --problem)")->check(CLI::Range(1, 1000000));
  app.add_option("--observations", o->observations, "Number of observations (instead of --problem)")
      ->check(CLI::Range(1, 1000000));
  app.add_option("--samples", o->samples, "Samples kept per chain")->check(CLI::Range(0, 1000000))->capture_default_str();
  app.add_option("--burnin", o->burnin, "Sweeps discarded before the first sample")
      ->check(CLI::Range(0, 100000000))
      ->capture_default_str();
  app.add_option("--thin", o->thin, "Sweeps between kept samples")->check(CLI::Range(1, 1000000))->capture_default_str();
  app.add_option("--chains", o->chains, "Independent chains (run in parallel on --threads)")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  // The world-model prior's settings: one flag per plain parameter of the ipomdp entry (those a
  // number or word gives; its concentrations take hyperpriors, which a spec writes).
  for (const Param& p : default_registry().require(EntryKind::world_prior, "ipomdp").params) {
    if (!p.priors.empty() || !(p.type == ParamType::integer || p.type == ParamType::real || p.type == ParamType::word)) continue;
    const std::string name = p.name;
    std::string help = fmt::format("model: the ipomdp prior's {}: {}, {} (default {})", name, p.doc, p.type_text(),
                                   format_value(*p.default_value));
    if (name == "initial_states") help += "; policy: K0 of the controller chains (0: the beam sampler's default)";
    CLI::Option* flag = app.add_option_function<std::string>(
        "--" + flag_name(name), [o, name](const std::string& v) { o->world[name] = v; }, help);
    flag->type_name(p.type == ParamType::word ? "WORD" : "VALUE");
    if (p.type == ParamType::word) flag->check(CLI::IsMember(p.choices));
  }

  return [o, &g] {
    const auto t0 = std::chrono::steady_clock::now();
    if (o->problem.empty() && (o->actions == 0 || o->observations == 0))
      throw UsageError("give --problem PROBLEM, or both --actions N and --observations N");
    if (!o->problem.empty() && (o->actions != 0 || o->observations != 0))
      throw UsageError("give either --problem or --actions/--observations, not both");
    const Dataset data = read_data(o->data);
    std::optional<Pomdp> domain;
    if (!o->problem.empty()) domain = load_problem(o->problem);
    const int A = domain ? domain->num_actions() : o->actions;
    const int Z = domain ? domain->num_observations() : o->observations;
    const std::string what = domain ? o->problem : fmt::format("--actions {} --observations {}", A, Z);
    const RunSchedule schedule{o->burnin, o->samples, o->thin};
    const bool model = o->kind == "model";

    std::vector<ChainTrace> traces;
    std::vector<std::pair<std::string, std::string>> files;  // relative path, content
    nlohmann::json options;
    int max_state_hits = 0, skipped = 0, used_steps = 0;
    int truncation_hits = 0;  // weak limit: post-burn-in sweeps whose states visit every one of the K (it binds)
    int opt_truncation = 0;   // the weak limit's K
    long split_merge_accepted = 0;
    if (model) {
      const IpomdpProblem problem =
          domain ? IpomdpProblem::from_domain(*domain) : IpomdpProblem::from_data(data, A, Z);
      check_data(data, o->data, what, A, Z, &problem.rewards, false);
      IpomdpOptions opt = ipomdp_schema().decode(ipomdp_call(*o));
      opt.schedule = schedule;
      opt_truncation = opt.truncation;
      options = sampler_json(opt.beam_options());
      options["kernel"] = to_string(opt.kernel);
      if (opt.kernel == WorldKernel::weak_limit) {
        options["truncation"] = opt.truncation;
        options["initial_states"] = opt.initial_states > 0 ? opt.initial_states : opt.truncation;
        options["split_merge"] = opt.split_merge;
        options["replicas"] = opt.tempering.replicas;
        if (opt.tempering.replicas > 1) options["hottest"] = opt.tempering.hottest;
      }
      options["reward_values"] = problem.rewards.values();
      used_steps = data.num_steps();
      const auto chains = run_ipomdp_chains(data, problem, opt, o->chains, g.threads, g.seed);
      for (std::size_t c = 0; c < chains.size(); ++c) {
        traces.push_back(chains[c].trace());
        max_state_hits += chains[c].max_state_hits;
        skipped += chains[c].skipped_episodes;
        if (opt.kernel == WorldKernel::weak_limit)
          for (const IterationStats& st : chains[c].stats) {  // after the burn-in: the random start uses every state
            truncation_hits += st.iteration > schedule.burn_in && st.num_states >= opt.truncation ? 1 : 0;
            split_merge_accepted += st.split_merge_accepted;
          }
        for (std::size_t i = 0; i < chains[c].samples.size(); ++i)
          files.emplace_back(fmt::format("samples/model_{}_{}.POMDP", c, i), to_cassandra(chains[c].samples[i].pomdp));
      }
    } else {
      if (o->world.count("sampler") && o->world.at("sampler") != to_string(WorldKernel::beam))
        throw UsageError("--sampler weak_limit is for world models: the policy posterior uses the beam sampler "
                         "(approach #3 gives the policy chain pseudo-counts, which the weak limit does not take)");
      check_data(data, o->data, what, A, Z, nullptr, true);
      IfscOptions opt;
      opt.schedule = schedule;
      if (const int k0 = static_cast<int>(ipomdp_call(*o).integer("initial_states")); k0 > 0) opt.sampler.initial_states = k0;
      options = sampler_json(opt.sampler);
      used_steps = data.num_steps(Source::expert);
      if (used_steps == 0)
        say(g, fmt::format("note         {} has no expert steps: the samples are draws from the prior\n", o->data));
      const auto chains = run_ifsc_chains(data, A, Z, opt, o->chains, g.threads, g.seed);
      for (std::size_t c = 0; c < chains.size(); ++c) {
        traces.push_back(chains[c].trace());
        max_state_hits += chains[c].max_state_hits;
        skipped += chains[c].skipped_episodes;
        for (std::size_t i = 0; i < chains[c].samples.size(); ++i)
          files.emplace_back(fmt::format("samples/policy_{}_{}.json", c, i),
                             chains[c].samples[i].fsc.to_json().dump(1) + "\n");
      }
    }

    std::vector<SummaryRow> rows = {
        summarize("log_joint", retained(traces, schedule, &ChainTrace::log_joint)),
        summarize("log_likelihood", retained(traces, schedule, &ChainTrace::log_likelihood)),
        summarize("states", retained(traces, schedule, &ChainTrace::states)),
        summarize("alpha", retained(traces, schedule, &ChainTrace::alpha0)),
        summarize("gamma", retained(traces, schedule, &ChainTrace::gamma)),
    };
    nlohmann::json quantities = nlohmann::json::array();
    for (const auto& r : rows) quantities.push_back(to_json(r));
    nlohmann::json summary = {{"kind", o->kind},
                              {"data", o->data},
                              {"problem", o->problem},
                              {"actions", A},
                              {"observations", Z},
                              {"histories", data.histories.size()},
                              {"steps_used", used_steps},
                              {"chains", o->chains},
                              {"burnin", o->burnin},
                              {"samples", o->samples},
                              {"thin", o->thin},
                              {"seed", g.seed},
                              {"draws", "the retained samples of every chain"},
                              {"max_state_hits", max_state_hits},
                              {"truncation_hits", truncation_hits},
                              {"split_merge_accepted", split_merge_accepted},
                              {"skipped_episodes", skipped},
                              {"quantities", quantities}};
    if (!g.out_dir.empty()) {
      const std::filesystem::path dir(g.out_dir);
      for (const auto& [rel, content] : files) write_file_atomic(dir / rel, content);
      std::string csv = "chain,sweep,log_joint,log_likelihood,states,alpha,gamma\n";
      for (std::size_t c = 0; c < traces.size(); ++c) {
        const ChainTrace& t = traces[c];
        for (std::size_t i = 0; i < static_cast<std::size_t>(t.size()); ++i)
          csv += fmt::format("{},{},{},{},{},{},{}\n", c, t.sweep[i], t.log_joint[i], t.log_likelihood[i],
                             static_cast<int>(t.states[i]), t.alpha0[i], t.gamma[i]);
      }
      write_file_atomic(dir / "trace.csv", csv);
      const nlohmann::json meta = {
          {"format", "ppi-posterior-trace"},
          {"version", 1},
          {"ppi_version", PPI_VERSION},
          {"eigen_version", eigen_version()},
          {"versions", build_versions()},
          {"kind", o->kind},
          {"data", o->data},
          {"problem", o->problem},
          {"seed", g.seed},
          {"chain_streams", "chain c uses make_rng(seed, {c})"},
          {"chains", o->chains},
          {"schedule", {{"burnin", o->burnin}, {"samples", o->samples}, {"thin", o->thin}}},
          {"options", options},
          {"columns", {"chain", "sweep", "log_joint", "log_likelihood", "states", "alpha", "gamma"}},
          {"rows", traces.empty() ? 0 : traces.size() * static_cast<std::size_t>(traces.front().size())}};
      write_file_atomic(dir / "trace.json", meta.dump(2) + "\n");
      write_file_atomic(dir / "summary.json", summary.dump(2) + "\n");
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (g.json) {
      nlohmann::json j = summary;
      j["seconds"] = seconds;
      j["threads"] = g.threads;
      emit_json(j);
    } else {
      say(g, fmt::format("posterior    {} of {} ({} histories, {} steps used)\n", o->kind, o->data,
                         data.histories.size(), used_steps));
      say(g, fmt::format("schedule     {} chains × ({} burn-in + {} samples × thin {}) sweeps, seed {}\n", o->chains,
                         o->burnin, o->samples, o->thin, g.seed));
      say(g, "\n" + format_summary_table(rows) + "\n");
      // The chains' agreement on the log likelihood (rows[1]): R̂ < 1.05 (kAgreeingRhat).
      if (const SummaryRow& ll = rows[1]; chains_disagree(ll))
        say(g, fmt::format("warning      the chains disagree on the log likelihood (R_hat {:.2f} >= {:.2f}): some have not reached "
                           "the posterior yet; run longer (--burnin: the world-model chains of docs/results/posterior.md "
                           "needed about 5000 sweeps)\n",
                           ll.rhat, kAgreeingRhat));
      if (max_state_hits > 0) say(g, fmt::format("warning      the K_max guard fired in {} sweeps\n", max_state_hits));
      if (truncation_hits > 0)
        say(g, fmt::format("warning      the chains used all {} states of the truncation in {} sweeps: raise --truncation\n",
                           opt_truncation, truncation_hits));
      say(g, fmt::format("time         {:.3f} s on {} threads\n", seconds, g.threads));
      if (!g.out_dir.empty())
        say(g, fmt::format("wrote        {} samples, trace.csv, trace.json, summary.json in {}\n", files.size(), g.out_dir));
    }
    return 0;
  };
}

}  // namespace ppi::cli
