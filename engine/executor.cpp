#include "engine/executor.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "engine/kernel.hpp"
#include "inference/distributions.hpp"
#include "inference/planning/plan_chain.hpp"
#include "runtime/parallel.hpp"
#include "runtime/rng.hpp"
#include "runtime/timing.hpp"

namespace ppi {
namespace {

using timing::seconds_since;

/// A step's kernel, built through the registry: a prior's posterior sampler becomes a prior step
/// that draws the variable the step updates; every other kernel comes from its own factory.
std::unique_ptr<Kernel> build_kernel(const KernelContext& ctx) {
  const Entry* e = ctx.registry.find(EntryKind::kernel, ctx.step.kernel);
  if (!e) throw std::logic_error(fmt::format("kernel '{}' is not registered", ctx.step.kernel));
  if (e->kernel().make) {
    std::unique_ptr<Kernel> k = e->kernel().make(ctx);
    if (!k) throw std::logic_error(fmt::format("kernel '{}': its factory returned nothing", e->name));
    return k;
  }
  if (e->kernel().make_prior) {
    const FactorRole target = ctx.step.updates == StepTarget::policy ? FactorRole::policy_prior : FactorRole::world_prior;
    const ResolvedCall* prior = ctx.factor(target);
    if (!prior)
      throw std::logic_error(fmt::format("kernel '{}' updates {} but the graph has no prior for it", e->name, notation(ctx.step.updates)));
    return make_prior_step(e->kernel().make_prior(*prior), target);
  }
  throw std::logic_error(fmt::format("kernel '{}' is registered without an implementation (no factory)", e->name));
}

/// Calls f, turning any exception into a KernelFailure that names the kernel and the place.
template <class F>
auto guarded(const std::string& kernel, const std::function<std::string()>& where, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const KernelFailure&) {
    throw;
  } catch (const std::exception& e) {
    throw KernelFailure(kernel, where(), e.what());
  }
}

struct ChainOutput {
  std::vector<RecordedSample> samples;
  std::vector<SweepRecord> trace;
  bool interrupted = false;
  WarmStart warm;
};

SweepRecord record_of(const InferenceState& st) {
  SweepRecord r;
  r.chain = st.chain();
  r.phase = st.phase;
  r.sweep = st.sweep;
  r.temperature = st.temperature;
  if (st.has_world()) {
    r.world_states = st.world_stats().num_states;
    r.world_log_joint = st.world_stats().log_joint;
    r.world_log_likelihood = st.world_stats().log_likelihood;
    r.world_alpha = st.world_stats().alpha0;
    r.world_gamma = st.world_stats().gamma;
  }
  if (st.has_policy()) {
    r.policy_nodes = st.policy_stats().num_states;
    r.policy_log_joint = st.policy_stats().log_joint;
    r.policy_alpha = st.policy_stats().alpha0;
    r.policy_gamma = st.policy_stats().gamma;
  }
  r.notes = st.notes();
  return r;
}

}  // namespace

KernelFailure::KernelFailure(std::string kernel, std::string where, const std::string& what)
    : std::runtime_error(fmt::format("kernel {} failed ({}): {}", kernel, where, what)),
      kernel_(std::move(kernel)),
      where_(std::move(where)),
      reason_(what) {}

std::vector<double> InferenceResult::weights() const {
  std::vector<double> log_w;
  for (const RecordedSample& s : samples) log_w.push_back(s.log_weight);
  return dist::normalised_weights(log_w);  // every log-weight −∞ (or +∞): no information, equal weights
}

double InferenceResult::effective_sample_size() const { return dist::effective_sample_size(weights()); }

FactorGraph size_to_environment(FactorGraph graph, const Registry& registry, int true_states) {
  for (GraphFactor& f : graph.factors) {
    if (!f.entry) continue;
    const Entry* e = registry.find(f.entry->kind, f.entry->entry);
    if (!e) continue;
    for (Argument& a : f.entry->args) {
      const Param* p = e->param(a.name);
      if (p && p->environment_cap > 0 && a.value.type == Value::Type::integer && a.value.integer == 0) {
        if (true_states <= 0)
          throw std::invalid_argument(fmt::format("{}({} = 0) means min({}, |S|), but the environment's number of states is unknown",
                                                  f.entry->entry, a.name, p->environment_cap));
        a.value = Value::of_integer(std::min<long long>(p->environment_cap, true_states));
      }
    }
  }
  return graph;
}

InferenceResult run_inference(const InferenceProgram& program, const FactorGraph& graph, const Registry& registry,
                              std::shared_ptr<const InferenceInputs> inputs, const ExecutorOptions& options) {
  const ResolvedCall& s = program.settings;
  const long long burnin = s.integer_or("burnin", 0), samples = s.integer_or("samples", 1), thin = std::max(1LL, s.integer_or("thin", 1));
  const long long pool = s.integer_or("pool", samples);
  const long long sweeps_total = burnin + samples * thin;
  const GraphFactor* coupling = graph.factor(FactorRole::coupling);
  const auto lookup = [&](std::string_view name) { return graph.schedule(name); };
  const auto temperature = [&](long long k) {
    return coupling && coupling->scale ? scale_at(registry, *coupling->scale, std::max(1LL, k), lookup) : 1.0;
  };
  const int chains = static_cast<int>(std::max(1LL, program.chains));

  InferenceResult result;
  const auto t_sampling = std::chrono::steady_clock::now();
  std::vector<ChainOutput> outputs(static_cast<std::size_t>(chains));
  parallel_for(chains, options.threads, [&](int c) {
    Rng rng = make_rng(options.seed, {static_cast<std::uint64_t>(c)});
    InferenceState st(inputs, c);
    st.threads = std::max(1, options.threads / chains);
    if (options.warm_start && static_cast<std::size_t>(c) < options.warm_start->size())
      st.warm_from = &(*options.warm_start)[static_cast<std::size_t>(c)];
    ChainOutput& out = outputs[static_cast<std::size_t>(c)];
    for (const ProgramPhase& phase : program.phases) {
      if (phase.repeat == PhaseRepeat::per_sample) continue;
      st.phase = phase.name;
      st.sweep = 0;
      st.burnin = phase.repeat == PhaseRepeat::fit ? 0 : burnin;
      st.sweeps = phase.repeat == PhaseRepeat::fit ? 1 : phase.repeat == PhaseRepeat::pool ? burnin + pool * thin : sweeps_total;
      st.temperature = phase.repeat == PhaseRepeat::sweeps ? temperature(1) : 1.0;
      const auto where = [&] { return fmt::format("phase {}, sweep {}, chain {}", st.phase, st.sweep, c); };
      std::vector<std::unique_ptr<Kernel>> kernels;
      for (const KernelApplication& step : phase.steps) {
        const KernelContext ctx{registry, graph, program, step, inputs->planners};
        kernels.push_back(guarded(step.kernel, where, [&] { return build_kernel(ctx); }));
      }
      for (std::size_t i = 0; i < kernels.size(); ++i)
        guarded(phase.steps[i].kernel, where, [&] { kernels[i]->begin(st, rng); });
      for (long long k = 1; k <= st.sweeps; ++k) {
        if (options.interrupted && options.interrupted()) {
          out.interrupted = true;
          return;
        }
        st.sweep = k;
        if (phase.repeat == PhaseRepeat::sweeps) st.temperature = temperature(k);
        st.clear_notes();
        for (std::size_t i = 0; i < kernels.size(); ++i)
          guarded(phase.steps[i].kernel, where, [&] { kernels[i]->sweep(st, rng); });
        out.trace.push_back(record_of(st));
        const bool recorded = phase.repeat == PhaseRepeat::fit || (k > st.burnin && (k - st.burnin) % thin == 0);
        if (!recorded) continue;
        if (phase.repeat == PhaseRepeat::pool) {
          st.pool.push_back(st.world());
        } else {
          RecordedSample r;
          if (st.has_world()) r.world = st.world();
          if (st.has_policy()) r.policy = st.policy();
          r.chain = c;
          r.sweep = phase.repeat == PhaseRepeat::fit ? 0 : k;
          out.samples.push_back(std::move(r));
        }
      }
      for (std::size_t i = 0; i < kernels.size(); ++i) guarded(phase.steps[i].kernel, where, [&] { kernels[i]->end(st); });
    }
    out.warm = std::move(st.warm_to);
  });
  for (ChainOutput& out : outputs) {
    result.final_states.push_back(std::move(out.warm));
    result.interrupted = result.interrupted || out.interrupted;
    for (RecordedSample& r : out.samples) result.samples.push_back(std::move(r));
    for (SweepRecord& r : out.trace) {
      if (const auto it = r.notes.find("mh_accept"); it != r.notes.end()) {
        ++result.mh_proposals;
        result.mh_accepted += it->second > 0 ? 1 : 0;
      }
      result.trace.push_back(std::move(r));
    }
  }
  result.seconds_sampling = seconds_since(t_sampling);
  if (result.interrupted || options.chains_only) return result;

  // 2. plan(M) of every recorded world model.
  const bool weighs = std::any_of(program.phases.begin(), program.phases.end(),
                                  [](const ProgramPhase& p) { return p.repeat == PhaseRepeat::per_sample; });
  const auto t_planning = std::chrono::steady_clock::now();
  const int n = static_cast<int>(result.samples.size());
  if ((options.plan_samples || weighs) && !inputs->planners.empty()) {
    const PlanChain chain = options.plan_controllers ? inputs->planners : acting_planners(inputs->planners);
    result.planned.assign(static_cast<std::size_t>(n), nullptr);
    parallel_for(n, options.threads, [&](int i) {
      const RecordedSample& r = result.samples[static_cast<std::size_t>(i)];
      if (!r.world) return;
      const std::uint64_t seed = derive_seed(options.seed, {kPlanStream, static_cast<std::uint64_t>(i)});
      result.planned[static_cast<std::size_t>(i)] = guarded(
          "plan", [&] { return fmt::format("solving recorded sample {}", i + 1); },
          [&] { return std::make_shared<const SolvedModel>(solve_plan_chain(r.world->pomdp, chain, seed)); });
    });
  }
  result.seconds_planning = seconds_since(t_planning);

  // 3. per-sample phases.
  const auto t_weighting = std::chrono::steady_clock::now();
  for (const ProgramPhase& phase : program.phases) {
    if (phase.repeat != PhaseRepeat::per_sample) continue;
    InferenceState st(inputs, 0);
    st.phase = phase.name;
    st.samples = result.samples;
    st.planned = result.planned;
    st.sweep = st.sweeps = sweeps_total;
    st.burnin = burnin;
    st.temperature = temperature(sweeps_total);
    Rng begin_rng = make_rng(options.seed, {kWeightStream});
    for (const KernelApplication& step : phase.steps) {
      const auto where = [&] { return fmt::format("phase {}", phase.name); };
      const KernelContext ctx{registry, graph, program, step, inputs->planners};
      std::unique_ptr<Kernel> kernel = guarded(step.kernel, where, [&] { return build_kernel(ctx); });
      guarded(step.kernel, where, [&] { kernel->begin(st, begin_rng); });
      std::vector<double> factor(static_cast<std::size_t>(n), 0.0);
      st.prepare_concurrent_reads();  // the weigh() calls below share `st` across threads
      parallel_for(n, options.threads, [&](int i) {
        Rng rng = make_rng(options.seed, {kWeightStream, static_cast<std::uint64_t>(i)});
        factor[static_cast<std::size_t>(i)] = guarded(
            step.kernel, [&] { return fmt::format("phase {}, recorded sample {}", phase.name, i + 1); },
            [&] { return kernel->weigh(st, i, rng); });
      });
      for (int i = 0; i < n; ++i) {
        const double f = factor[static_cast<std::size_t>(i)];
        if (std::isnan(f)) throw KernelFailure(step.kernel, fmt::format("phase {}, recorded sample {}", phase.name, i + 1), "the log-weight is NaN");
        st.samples[static_cast<std::size_t>(i)].log_weight += f;
      }
    }
    result.samples = std::move(st.samples);
  }
  result.seconds_weighting = seconds_since(t_weighting);
  return result;
}

}  // namespace ppi
