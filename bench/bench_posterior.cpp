// Benchmark: posterior quality of the iPOMDP world model.
//
// The experiment of the table, for every problem and every sampler VARIANT side by side,
// with the data and the scores made by the ppi executable of the same build:
//   * data: random-policy histories from `ppi simulate`: training `ppi --seed S simulate
//     builtin:P --policy random --episodes 100 --steps 25`, held-out the same with --seed S+1 and
//     --episodes 200;
//   * the sampler as `ppi --seed S+2 posterior model TRAIN --problem builtin:P --chains C` runs it
//     (run_ipomdp_chains, IpomdpOptions with the default priors): burn-in B, then 50 samples
//     thinned by 10 (B = 500: the paper's 1000 sweeps per update); a variant changes the options;
//   * the score: every model of a variant is written as a .POMDP file and scored by
//     `ppi --json score DIR --histories HELD --train TRAIN --reference builtin:P`: held-out
//     log p(o | a) per step of the true model, of ppi's one-state model of the training data, the
//     mean over the samples (impossible models left out, as ppi score does) and the samples'
//     equal-weight mixture (the posterior predictive); share of the gap recovered =
//     (x − one-state) / (true − one-state);
//   * diagnostics (inference/mcmc_diagnostics.hpp) over every post-burn-in sweep of every chain:
//     split R-hat and bulk ESS of the log likelihood (log p(Y | S, Θ) along the sampled path) and
//     of the log joint; the instantiated states K of the samples (min–max) beside the true |S|;
//   * speed: CPU seconds per chain and sweeps per CPU second. The chains run on worker threads,
//     so the CPU time is the process's (std::clock) over the sampler call, divided by the chains.
// Then the same models' log p(o | a) per step on the training data (a model that fits the training
// data worse than the truth underfits), and every chain's means over its post-burn-in sweeps
// (states, log likelihood, log joint, α0, γ: chains stuck in different places show here).
// Reference row "EM, true |S|": Baum–Welch (inference/em.hpp) with the true number of states on
// the same training data, best of --em-restarts random restarts (seed S+3), scored the same way:
// if it recovers much more of the gap than the samples, models of that size that predict well
// exist and the sampler does not reach them.
// Every random draw comes from make_rng streams of the seeds above: the numbers do not depend on
// --threads.
//
// Usage: bench_posterior [--problems a,b,c] [--variants key,...|all] [--chains N] [--burnin B]
//                        [--seed S] [--threads T] [--em-restarts R] [--ppi PATH] [--data-dir DIR]
//                        [--quick] [--list]
//   --problems    default tiger,network,shuttle,gridworld,hallway (built-in problems)
//   --variants    keys from --list, comma-separated, or "all"; default: the variants marked default
//   --chains      default 4;  --burnin default 500;  --seed default 1;  --threads default 2
//   --ppi         the ppi executable (default: ../ppi beside this benchmark's directory)
//   --data-dir    where the histories and the models go (default $TMPDIR/ppi-bench-posterior)
//   --quick       tiger and network, 2 chains, burn-in 100 (a smoke run)
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "inference/chains.hpp"
#include "inference/em.hpp"
#include "inference/finite_gibbs.hpp"
#include "inference/prior_chain.hpp"
#include "inference/ipomdp_posterior.hpp"
#include "inference/mcmc_diagnostics.hpp"
#include "runtime/history.hpp"
#include "stdlib/cassandra.hpp"
#include "stdlib/problem_source.hpp"

using namespace ppi;
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Config {
  int chains = 4;
  int burnin = 500;
  int threads = 2;
  int em_restarts = 4;
  std::uint64_t seed = 1;
  fs::path ppi;
  fs::path data_dir;
};

/// One problem's data and references.
struct Setup {
  std::string name;
  Pomdp truth;
  IpomdpProblem problem;
  fs::path train_file, held_file;  ///< written by `ppi simulate`
  Dataset train;
};

/// What a variant returns: its models (to be scored) and its diagnostics.
struct VariantRun {
  std::vector<Pomdp> models;
  std::vector<int> states;       ///< instantiated states of each model (K; the model may add the aggregate one)
  /// [chain][post-burn-in sweep]; empty: not an MCMC run.
  ChainDraws log_likelihood, log_joint, num_states, alpha0, gamma;
  double cpu_per_chain = kNaN;   ///< CPU seconds per chain (per fit for EM: all restarts)
  double sweeps_per_second = kNaN;
  int max_state_hits = 0, skipped_episodes = 0;
  long split_merge_proposed = 0, split_merge_accepted = 0;  ///< over every sweep of every chain
};

using RunVariant = std::function<VariantRun(const Setup&, const Config&)>;

struct Variant {
  std::string key;   ///< what --variants names
  std::string name;  ///< what the tables print
  RunVariant run;
  bool by_default = true;
};

double process_cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

/// Appends one chain's post-burn-in trace (log likelihood, log joint, states, α0, γ) to `out`.
void add_trace(VariantRun& out, const std::vector<IterationStats>& stats, int burn_in) {
  const auto after_burn_in = [&](auto IterationStats::*field) {
    std::vector<double> x;
    for (const IterationStats& st : stats)
      if (st.iteration > burn_in) x.push_back(static_cast<double>(st.*field));
    return x;
  };
  out.log_likelihood.push_back(after_burn_in(&IterationStats::log_likelihood));
  out.log_joint.push_back(after_burn_in(&IterationStats::log_joint));
  out.num_states.push_back(after_burn_in(&IterationStats::num_states));
  out.alpha0.push_back(after_burn_in(&IterationStats::alpha0));
  out.gamma.push_back(after_burn_in(&IterationStats::gamma));
}

/// A world-model sampler variant: `ppi posterior model`'s run with the options changed by `tweak`
/// (applied after the schedule is set from --burnin, so a variant may change the schedule too).
RunVariant sampler(std::function<void(IpomdpOptions&)> tweak) {
  return [tweak](const Setup& s, const Config& c) {
    IpomdpOptions options;
    options.schedule = RunSchedule{c.burnin, 50, 10};
    tweak(options);
    const double t0 = process_cpu_seconds();
    const auto chains = run_ipomdp_chains(s.train, s.problem, options, c.chains, c.threads, c.seed + 2);
    const double cpu = process_cpu_seconds() - t0;
    VariantRun out;
    for (const auto& chain : chains) {
      add_trace(out, chain.stats, options.schedule.burn_in);
      for (const IpomdpSample& smp : chain.samples) {
        out.models.push_back(smp.pomdp);
        out.states.push_back(smp.num_instantiated);
      }
      out.max_state_hits += chain.max_state_hits;
      out.skipped_episodes += chain.skipped_episodes;
      out.split_merge_proposed += static_cast<long>(options.split_merge) * static_cast<long>(chain.stats.size());
      for (const IterationStats& st : chain.stats) out.split_merge_accepted += st.split_merge_accepted;
    }
    out.cpu_per_chain = cpu / c.chains;
    out.sweeps_per_second = options.schedule.total_sweeps() / out.cpu_per_chain;
    return out;
  };
}

/// The world model's view of `histories` for the setup's problem.
IohmmData world_data(const Setup& s, const Dataset& histories) {
  return world_model_data(histories, s.problem.num_actions, s.problem.num_observations, s.problem.rewards);
}

/// Appends a chain run by hand (not by `ppi posterior model`'s run_ipomdp_chains): its trace
/// after `burn_in` and its samples as models.
void add_run(VariantRun& out, const Setup& s, const RunResult& run, int burn_in, const BeamSamplerOptions& prior) {
  add_trace(out, run.stats, burn_in);
  for (const HdpSample& smp : run.samples) {
    const IpomdpSample m = to_ipomdp_sample(smp, s.problem, prior);
    out.models.push_back(m.pomdp);
    out.states.push_back(m.num_instantiated);
  }
}

/// Warm start: each chain first runs the full schedule on the first half of the
/// training episodes (the update before), then continues on all of them (PriorKernel::resume) with
/// `burn_in` sweeps before the same 50 × 10 samples. Only the second run is timed and traced:
/// it is what an update costs. Chains run one after another (the timing is process CPU).
RunVariant warm_started(int burn_in) {
  return [burn_in](const Setup& s, const Config& c) {
    const IpomdpOptions options;  // the default kernel: weak limit, K = 30
    const auto kernel = world_kernel(options);
    Dataset half = s.train;
    half.histories.resize(half.histories.size() / 2);
    const IohmmData first = world_data(s, half);
    const IohmmData all = world_data(s, s.train);
    const RunSchedule schedule{burn_in, 50, 10};
    VariantRun out;
    double cpu = 0;
    for (int chain = 0; chain < c.chains; ++chain) {
      Rng rng = make_rng(c.seed + 2, {static_cast<std::uint64_t>(chain)});
      const auto before = kernel->start(first, rng);
      run_chain(*before, RunSchedule{c.burnin, 50, 10}, rng);
      const double t0 = process_cpu_seconds();
      const auto resumed = kernel->resume(all, *before->snapshot(), rng);
      const RunResult run = run_chain(*resumed, schedule, rng);
      cpu += process_cpu_seconds() - t0;
      add_run(out, s, run, burn_in, options.sampler);
    }
    out.cpu_per_chain = cpu / c.chains;
    out.sweeps_per_second = schedule.total_sweeps() / out.cpu_per_chain;
    return out;
  };
}

/// Warm starts over an agent's updates: `updates` updates on growing prefixes of the training
/// episodes (1/U, 2/U, …, all), each the paper's 1000 sweeps (c.burnin burn-in + 50 × 10), every
/// update's chains continuing from the previous update's last state (PriorKernel::resume). Only
/// the last update is timed, traced and scored: the chains an agent with `warm_start = on` plans
/// with at its U-th update.
RunVariant warm_updates(int updates) {
  return [updates](const Setup& s, const Config& c) {
    const IpomdpOptions options;
    const auto kernel = world_kernel(options);
    const RunSchedule schedule{c.burnin, 50, 10};
    VariantRun out;
    double cpu = 0;
    const std::size_t episodes = s.train.histories.size();
    for (int chain = 0; chain < c.chains; ++chain) {
      Rng rng = make_rng(c.seed + 2, {static_cast<std::uint64_t>(chain)});
      std::unique_ptr<PriorChain> current;
      for (int u = 1; u <= updates; ++u) {
        Dataset prefix = s.train;
        prefix.histories.resize(episodes * static_cast<std::size_t>(u) / static_cast<std::size_t>(updates));
        const IohmmData data = world_data(s, prefix);
        const double t0 = process_cpu_seconds();
        current = current ? kernel->resume(data, *current->snapshot(), rng) : kernel->start(data, rng);
        const RunResult run = run_chain(*current, schedule, rng);
        if (u < updates) continue;
        cpu += process_cpu_seconds() - t0;
        add_run(out, s, run, schedule.burn_in, options.sampler);
      }
    }
    out.cpu_per_chain = cpu / c.chains;
    out.sweeps_per_second = schedule.total_sweeps() / out.cpu_per_chain;
    return out;
  };
}

/// The parameter-noise reference: the posterior of a finite model with the true number of states
/// (gibbs_finite, symmetric Dir(1) start and transition rows, the default emission priors), chains of
/// 4× the burn-in + 50 × 10. Its per-sample share is what posterior samples of a model of the
/// right size give at this much data, mixing aside.
VariantRun finite_true_states(const Setup& s, const Config& c) {
  const IpomdpOptions defaults;
  FiniteGibbsOptions o;
  o.states = s.truth.num_states();
  o.emission_prior = defaults.sampler.emission_prior;
  const FiniteGibbsKernel kernel(o);
  const IohmmData data = world_data(s, s.train);
  const RunSchedule schedule{4 * c.burnin, 50, 10};
  VariantRun out;
  const double t0 = process_cpu_seconds();
  for (int chain = 0; chain < c.chains; ++chain) {
    Rng rng = make_rng(c.seed + 2, {static_cast<std::uint64_t>(chain)});
    const auto ch = kernel.start(data, rng);
    const RunResult run = run_chain(*ch, schedule, rng);
    add_run(out, s, run, schedule.burn_in, defaults.sampler);
  }
  out.cpu_per_chain = (process_cpu_seconds() - t0) / c.chains;
  out.sweeps_per_second = schedule.total_sweeps() / out.cpu_per_chain;
  return out;
}

/// The reference row: EM with the true number of states, best of c.em_restarts restarts.
VariantRun em_true_states(const Setup& s, const Config& c) {
  EmOptions options;
  options.states = s.truth.num_states();
  options.restarts = c.em_restarts;
  options.seed = c.seed + 3;
  const double t0 = process_cpu_seconds();
  const EmResult fit = fit_em(s.train, s.problem.num_actions, s.problem.num_observations, s.problem.rewards, options);
  VariantRun out;
  out.cpu_per_chain = process_cpu_seconds() - t0;
  out.models.push_back(to_pomdp(fit, s.truth.discount));
  out.states.push_back(fit.parameters.num_states());
  return out;
}

/// THE VARIANTS: one line each. Add a sampler configuration here to get its row in every table.
const std::vector<Variant>& variants() {
  static const std::vector<Variant> list = {
      {"beam", "beam (default priors)", sampler([](IpomdpOptions& o) { o.kernel = WorldKernel::beam; })},
      {"beam-k20", "beam, K0 = 20", sampler([](IpomdpOptions& o) { o.kernel = WorldKernel::beam, o.sampler.initial_states = 20; })},
      // Longer references (not run by default): do chains from 5 and from 20 states meet?
      {"beam-long", "beam, 10× burn-in", sampler([](IpomdpOptions& o) { o.kernel = WorldKernel::beam, o.schedule.burn_in *= 10; }), false},
      {"beam-k20-long", "beam, K0 = 20, 10× burn-in",
       sampler([](IpomdpOptions& o) { o.kernel = WorldKernel::beam, o.sampler.initial_states = 20, o.schedule.burn_in *= 10; }), false},
      {"beam-longer", "beam, 50× burn-in", sampler([](IpomdpOptions& o) { o.kernel = WorldKernel::beam, o.schedule.burn_in *= 50; }), false},
      {"wl30", "weak limit, K = 30", sampler([](IpomdpOptions& o) { o.kernel = WorldKernel::weak_limit, o.truncation = 30; })},
      // Where the chains start, and how long until they agree (not run by default).
      {"wl30-k5", "weak limit, K = 30, K0 = 5",
       sampler([](IpomdpOptions& o) { o.kernel = WorldKernel::weak_limit, o.truncation = 30, o.initial_states = 5; }), false},
      {"wl30-k10", "weak limit, K = 30, K0 = 10",
       sampler([](IpomdpOptions& o) { o.kernel = WorldKernel::weak_limit, o.truncation = 30, o.initial_states = 10; }), false},
      {"wl30-long", "weak limit, K = 30, 10× burn-in",
       sampler([](IpomdpOptions& o) { o.kernel = WorldKernel::weak_limit, o.truncation = 30, o.schedule.burn_in *= 10; }), false},
      {"wl60", "weak limit, K = 60", sampler([](IpomdpOptions& o) { o.kernel = WorldKernel::weak_limit, o.truncation = 60; }), false},
      {"wl30-sm5", "weak limit, K = 30, 5 split-merge/sweep",
       sampler([](IpomdpOptions& o) { o.kernel = WorldKernel::weak_limit, o.truncation = 30, o.split_merge = 5; })},
      {"wl30-pt4", "weak limit, K = 30, 4 tempered replicas",
       sampler([](IpomdpOptions& o) { o.kernel = WorldKernel::weak_limit, o.truncation = 30, o.tempering.replicas = 4; })},
      {"wl30-sm25", "weak limit, K = 30, 25 split-merge/sweep",
       sampler([](IpomdpOptions& o) { o.kernel = WorldKernel::weak_limit, o.truncation = 30, o.split_merge = 25; }), false},
      {"warm100", "weak limit, K = 30, warm start, 100 burn-in", warm_started(100)},
      {"warm0", "weak limit, K = 30, warm start, no burn-in", warm_started(0), false},
      {"warm-u5", "weak limit, K = 30, warm start, 5th of 5 updates", warm_updates(5), false},
      {"warm-u10", "weak limit, K = 30, warm start, 10th of 10 updates", warm_updates(10), false},
      {"em", "EM, true |S|", em_true_states},
      {"finite-true", "finite Gibbs, true |S|, 4× burn-in", finite_true_states, false},
  };
  return list;
}

// ---- running ppi itself -------------------------------------------------------------------------

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char ch : s) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return out + "'";
}

/// Runs a shell command, returns its standard output; exits on failure.
std::string run_command(const std::string& command) {
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) {
    fmt::print(stderr, "bench_posterior: cannot run: {}\n", command);
    std::exit(1);
  }
  std::string out;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
  if (pclose(pipe) != 0) {
    fmt::print(stderr, "bench_posterior: failed: {}\n", command);
    std::exit(1);
  }
  return out;
}

/// `ppi --seed SEED simulate builtin:P --policy random --episodes N --steps 25`: the file it wrote.
fs::path simulate(const Config& c, const std::string& problem, int episodes, std::uint64_t seed, const std::string& role) {
  const fs::path file = c.data_dir / fmt::format("{}-{}-seed{}.jsonl", problem, role, seed);
  run_command(fmt::format("{} --seed {} --quiet simulate builtin:{} --policy random --episodes {} --steps 25 --data {}",
                          quoted(c.ppi.string()), seed, problem, episodes, quoted(file.string())));
  return file;
}

/// What `ppi --json score MODELS --histories H --train TRAIN --reference builtin:P` reports.
struct Scores {
  double truth = kNaN, one_state = kNaN;  ///< the ceiling and the floor of the gap
  double mean = kNaN, mixture = kNaN;     ///< the models' mean score and their equal-weight mixture's
  int impossible = 0;                     ///< models giving some history probability 0 (left out of the mean)

  double share(double x) const { return (x - one_state) / (truth - one_state); }
};

Scores ppi_score(const Config& c, const std::string& problem, const fs::path& models, const fs::path& histories,
                 const fs::path& train) {
  const nlohmann::json j = nlohmann::json::parse(run_command(
      fmt::format("{} --json --threads {} score {} --histories {} --train {} --reference builtin:{}", quoted(c.ppi.string()),
                  c.threads, quoted(models.string()), quoted(histories.string()), quoted(train.string()), problem)));
  // JSON has no infinities: ppi writes −∞ (a held-out history impossible under every model) as null.
  const auto score = [](const nlohmann::json& x) { return x.is_null() ? -std::numeric_limits<double>::infinity() : x.get<double>(); };
  Scores out;
  out.truth = score(j.at("reference").at("score"));
  out.one_state = score(j.at("one_state").at("score"));
  out.mean = score(j.at("models").at("mean"));
  out.mixture = score(j.at("models").at("mixture"));
  out.impossible = j.at("models").at("impossible").get<int>();
  return out;
}

Setup make_setup(const Config& c, const std::string& name) {
  Setup s;
  s.name = name;
  s.truth = load_problem("builtin:" + name);
  s.problem = IpomdpProblem::from_domain(s.truth);
  s.train_file = simulate(c, name, 100, c.seed, "train");
  s.held_file = simulate(c, name, 200, c.seed + 1, "held");
  std::ifstream in(s.train_file);
  s.train = Dataset::read_jsonl(in, s.train_file.string());
  return s;
}

/// Writes the models as DIR/model_NNNN.POMDP (DIR emptied first) and scores them with `ppi score`
/// on the held-out and on the training histories.
std::pair<Scores, Scores> score_models(const Config& c, const Setup& s, const std::string& key, const std::vector<Pomdp>& models) {
  const fs::path dir = c.data_dir / "models" / s.name / key;
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (std::size_t i = 0; i < models.size(); ++i)
    std::ofstream(dir / fmt::format("model_{:04d}.POMDP", i)) << to_cassandra(models[i]);
  return {ppi_score(c, s.name, dir, s.held_file, s.train_file), ppi_score(c, s.name, dir, s.train_file, s.train_file)};
}

// ---- the tables ---------------------------------------------------------------------------------

/// A number with a typographic minus, or "—" when it is not finite.
std::string num(double x, int digits = 3) {
  if (!std::isfinite(x)) return std::isnan(x) ? "—" : (x < 0 ? "−∞" : "∞");
  std::string s = fmt::format("{:.{}f}", x, digits);
  if (s.front() == '-') s = "−" + s.substr(1);
  return s;
}

std::string states_text(const std::vector<int>& states, int truth) {
  const auto [lo, hi] = std::minmax_element(states.begin(), states.end());
  return *lo == *hi ? fmt::format("{} ({})", *lo, truth) : fmt::format("{}–{} ({})", *lo, *hi, truth);
}

struct Row {
  std::string main, train;
  std::vector<std::string> chains;
};

double mean(const std::vector<double>& x) {
  double s = 0;
  for (double v : x) s += v;
  return x.empty() ? kNaN : s / static_cast<double>(x.size());
}

/// The mean of every draw of every chain.
double mean(const ChainDraws& chains) {
  std::vector<double> all;
  for (const auto& c : chains) all.insert(all.end(), c.begin(), c.end());
  return mean(all);
}

/// A table cell: '|' escaped.
std::string cell(const std::string& text) {
  std::string out;
  for (char ch : text) out += ch == '|' ? std::string("\\|") : std::string(1, ch);
  return out;
}

Row make_row(const Config& c, const Setup& s, const Variant& v, const VariantRun& r) {
  const std::string variant = cell(v.name);
  const auto [held, train] = score_models(c, s, v.key, r.models);
  const bool mcmc = !r.log_likelihood.empty();
  const auto diag = [&](double (*f)(const ChainDraws&), const ChainDraws& d, int digits) { return mcmc ? num(f(d), digits) : "—"; };
  Row row;
  row.main = fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |", s.name, variant,
                         num(held.truth), num(held.one_state), num(held.mean), num(held.share(held.mean), 2),
                         num(held.share(held.mixture), 2), diag(split_rhat, r.log_likelihood, 2), diag(bulk_ess, r.log_likelihood, 0),
                         diag(split_rhat, r.log_joint, 2), diag(bulk_ess, r.log_joint, 0),
                         states_text(r.states, s.truth.num_states()), mcmc ? num(r.sweeps_per_second, 0) : "—",
                         num(r.cpu_per_chain, 2));
  std::string notes;
  if (held.impossible > 0)
    notes += fmt::format("{} of {} models give a held-out history probability 0; ", held.impossible, r.models.size());
  if (r.max_state_hits > 0) notes += fmt::format("K_max guard fired in {} sweeps; ", r.max_state_hits);
  if (r.split_merge_proposed > 0)
    notes += fmt::format("{} of {} split–merge proposals accepted; ", r.split_merge_accepted, r.split_merge_proposed);
  if (r.skipped_episodes > 0) notes += fmt::format("{} episode-sweeps skipped; ", r.skipped_episodes);
  if (!notes.empty()) notes.resize(notes.size() - 2);
  row.train = fmt::format("| {} | {} | {} | {} | {} | {} | {} |", s.name, variant, num(train.truth), num(train.one_state),
                          num(train.mean), mcmc ? num(mean(r.log_joint), 1) : "—",
                          notes.empty() ? "" : notes);
  for (std::size_t ch = 0; ch < r.log_likelihood.size(); ++ch)
    row.chains.push_back(fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |", s.name, variant, ch,
                                     num(mean(r.num_states[ch]), 1), num(mean(r.log_likelihood[ch]), 1),
                                     num(mean(r.log_joint[ch]), 1), num(mean(r.alpha0[ch]), 2), num(mean(r.gamma[ch]), 2)));
  return row;
}

// ---- the policy posterior (--policies) ----------------------------------------------------------

Dataset read_histories(const fs::path& file) {
  std::ifstream in(file);
  return Dataset::read_jsonl(in, file.string());
}

/// The same table for the iFSC policy posterior: expert histories of the true problem's PBVI
/// policy (`ppi solve`, 500 × 25, then `ppi simulate --policy ... --source expert`), 100 episodes to
/// train on and 200 held out; `ppi posterior policy`'s sampler (run_ifsc_chains, default priors) with
/// the same schedule; held-out log p(a | history) per step of every sampled controller by
/// `ppi score --policies`. The ceiling is 0 (the expert is deterministic given its history); the
/// floor its one-node controller of the training actions.
void policy_table(const Config& c, const std::vector<std::string>& problems) {
  fmt::print("\nHeld-out log p(a | history) per step of the expert's actions (PBVI 500 × 25 policy of the true problem); "
             "`ppi --seed {} posterior policy` with {} chains × ({} burn-in + 50 samples × thin 10) sweeps.\n\n",
             c.seed + 2, c.chains, c.burnin);
  fmt::print("| problem | expert | one node | samples mean | share of gap | share (mixture) | R-hat loglik | ESS loglik | "
             "R-hat log joint | ESS log joint | nodes sampled | sweeps/s |\n");
  fmt::print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|\n");
  for (const std::string& name : problems) {
    const Pomdp truth = load_problem("builtin:" + name);
    const fs::path dir = c.data_dir / "expert" / name;
    run_command(fmt::format("{} --seed {} --quiet solve builtin:{} --episodes 10 --out {}", quoted(c.ppi.string()), c.seed, name,
                            quoted(dir.string())));
    const auto simulate_expert = [&](int episodes, std::uint64_t seed, const std::string& role) {
      const fs::path file = c.data_dir / fmt::format("{}-expert-{}-seed{}.jsonl", name, role, seed);
      run_command(fmt::format("{} --seed {} --quiet simulate builtin:{} --policy {} --source expert --episodes {} --steps 25 --data {}",
                              quoted(c.ppi.string()), seed, name, quoted((dir / "policy.json").string()), episodes,
                              quoted(file.string())));
      return std::pair{file, read_histories(file)};
    };
    const auto [train_file, train] = simulate_expert(100, c.seed, "train");
    const auto [held_file, held] = simulate_expert(200, c.seed + 1, "held");
    const int A = truth.num_actions(), Z = truth.num_observations();
    IfscOptions options;
    options.schedule = RunSchedule{c.burnin, 50, 10};
    const double t0 = process_cpu_seconds();
    const auto chains = run_ifsc_chains(train, A, Z, options, c.chains, c.threads, c.seed + 2);
    const double cpu = (process_cpu_seconds() - t0) / c.chains;
    const fs::path samples = c.data_dir / "policies" / name;
    fs::remove_all(samples);
    fs::create_directories(samples);
    std::vector<int> nodes;
    ChainDraws ll, lj;
    for (const auto& chain : chains) {
      std::vector<double> l, j;
      for (const IterationStats& st : chain.stats)
        if (st.iteration > options.schedule.burn_in) l.push_back(st.log_likelihood), j.push_back(st.log_joint);
      ll.push_back(std::move(l));
      lj.push_back(std::move(j));
      for (const IfscSample& smp : chain.samples) {
        std::ofstream(samples / fmt::format("policy_{:04d}.json", nodes.size())) << smp.fsc.to_json().dump() << "\n";
        nodes.push_back(smp.num_instantiated);
      }
    }
    // Scored by ppi itself: `ppi score --policies`, the one-node floor from the training actions.
    const nlohmann::json sc = nlohmann::json::parse(run_command(fmt::format(
        "{} --json score --policies {} --histories {} --train {}", quoted(c.ppi.string()), quoted(samples.string()),
        quoted(held_file.string()), quoted(train_file.string()))));
    const auto score = [](const nlohmann::json& x) { return x.is_null() ? -std::numeric_limits<double>::infinity() : x.get<double>(); };
    const double floor = score(sc.at("one_node").at("score"));
    const double mean_score = score(sc.at("models").at("mean")), mixture = score(sc.at("models").at("mixture"));
    const auto share = [&](double x) { return (x - floor) / (0.0 - floor); };
    const auto [lo, hi] = std::minmax_element(nodes.begin(), nodes.end());
    fmt::print("| {} | 0 | {} | {} | {} | {} | {} | {} | {} | {} | {}–{} | {} |\n", name, num(floor), num(mean_score),
               num(share(mean_score), 2), num(share(mixture), 2), num(split_rhat(ll), 2), num(bulk_ess(ll), 0),
               num(split_rhat(lj), 2), num(bulk_ess(lj), 0), *lo, *hi, num(options.schedule.total_sweeps() / cpu, 0));
    std::fflush(stdout);
  }
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

[[noreturn]] void usage(int code) {
  fmt::print(stderr,
             "usage: bench_posterior [--problems a,b,c] [--variants name,...] [--chains N] [--burnin B] [--seed S]\n"
             "                       [--threads T] [--em-restarts R] [--ppi PATH] [--data-dir DIR] [--quick] [--list]\n"
             "                       [--policies]   (the iFSC policy posterior's table instead)\n");
  std::exit(code);
}

}  // namespace

int main(int argc, char** argv) {
  Config c;
  std::vector<std::string> problems = {"tiger", "network", "shuttle", "gridworld", "hallway"};
  std::vector<std::string> chosen;
  for (const Variant& v : variants())
    if (v.by_default) chosen.push_back(v.key);
  std::optional<std::string> ppi_path, data_dir;
  bool policies = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&] {
      if (i + 1 >= argc) usage(2);
      return std::string(argv[++i]);
    };
    if (arg == "--problems") problems = split_list(value());
    else if (arg == "--variants") chosen = split_list(value());
    else if (arg == "--chains") c.chains = std::max(1, std::atoi(value().c_str()));
    else if (arg == "--burnin") c.burnin = std::max(0, std::atoi(value().c_str()));
    else if (arg == "--seed") c.seed = std::strtoull(value().c_str(), nullptr, 10);
    else if (arg == "--threads") c.threads = std::max(1, std::atoi(value().c_str()));
    else if (arg == "--em-restarts") c.em_restarts = std::max(1, std::atoi(value().c_str()));
    else if (arg == "--ppi") ppi_path = value();
    else if (arg == "--data-dir") data_dir = value();
    else if (arg == "--policies") policies = true;
    else if (arg == "--quick") problems = {"tiger", "network"}, c.chains = 2, c.burnin = 100;
    else if (arg == "--list") {
      for (const Variant& v : variants())
        fmt::print("{:<14} {}{}\n", v.key, v.name, v.by_default ? "" : "  (not run by default)");
      return 0;
    } else usage(arg == "--help" || arg == "-h" ? 0 : 2);
  }
  std::vector<const Variant*> run;
  if (chosen == std::vector<std::string>{"all"}) {
    chosen.clear();
    for (const Variant& v : variants()) chosen.push_back(v.key);
  }
  for (const std::string& name : chosen) {
    const auto it = std::find_if(variants().begin(), variants().end(), [&](const Variant& v) { return v.key == name; });
    if (it == variants().end()) {
      fmt::print(stderr, "unknown variant '{}' (see --list)\n", name);
      return 2;
    }
    run.push_back(&*it);
  }
  c.ppi = ppi_path ? fs::path(*ppi_path) : fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "ppi";
  if (!fs::exists(c.ppi)) {
    fmt::print(stderr, "bench_posterior: no ppi executable at {} (build the ppi target, or give --ppi PATH)\n", c.ppi.string());
    return 2;
  }
  c.data_dir = data_dir ? fs::path(*data_dir) : fs::temp_directory_path() / "ppi-bench-posterior";
  fs::create_directories(c.data_dir);
  if (policies) {
    policy_table(c, problems);
    return 0;
  }

  fmt::print("Held-out log p(o | a) per step; training: `ppi --seed {} simulate builtin:P --episodes 100 --steps 25`, "
             "held-out: `--seed {} --episodes 200`; sampler: `ppi --seed {} posterior model` with {} chains × ({} burn-in + "
             "50 samples × thin 10) sweeps (variants may change the schedule); EM: seed {}, {} restarts. R-hat: split "
             "R-hat, ESS: bulk ESS, both over every post-burn-in sweep of every chain; sweeps/s per CPU second of one "
             "chain.\n\n",
             c.seed, c.seed + 1, c.seed + 2, c.chains, c.burnin, c.seed + 3, c.em_restarts);
  fmt::print("| problem | variant | true | one-state | samples mean | share of gap | share (mixture) | R-hat loglik | "
             "ESS loglik | R-hat log joint | ESS log joint | states sampled (true) | sweeps/s | CPU s/chain |\n");
  fmt::print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|\n");
  std::fflush(stdout);
  std::vector<std::string> train_rows, chain_rows;
  double total_cpu = 0;
  for (const std::string& name : problems) {
    const Setup s = make_setup(c, name);
    for (const Variant* v : run) {
      const VariantRun r = v->run(s, c);
      total_cpu += r.cpu_per_chain * (r.log_likelihood.empty() ? 1 : c.chains);
      const Row row = make_row(c, s, *v, r);
      fmt::print("{}\n", row.main);
      std::fflush(stdout);
      train_rows.push_back(row.train);
      chain_rows.insert(chain_rows.end(), row.chains.begin(), row.chains.end());
    }
  }
  fmt::print("\nTraining data log p(o | a) per step under the same models:\n\n");
  fmt::print("| problem | variant | true | one-state | models mean | log joint (mean) | notes |\n|---|---|---:|---:|---:|---:|---|\n");
  for (const std::string& r : train_rows) fmt::print("{}\n", r);
  fmt::print("\nEvery chain, means over its post-burn-in sweeps:\n\n");
  fmt::print("| problem | variant | chain | states | log likelihood | log joint | α0 | γ |\n|---|---|---:|---:|---:|---:|---:|---:|\n");
  for (const std::string& r : chain_rows) fmt::print("{}\n", r);
  fmt::print("\nCPU seconds in the samplers and EM: {:.1f}\n", total_cpu);
  return 0;
}
