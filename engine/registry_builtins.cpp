// The built-in entries of the registry. Every default below is taken from the option struct of
// the algorithm it configures (PbviOptions, ipomdp_default_options(), RunSchedule, ...) so a
// number lives in one place. Where the paper leaves a point open, the help text says what ppi does;
// docs/choices.md lists those choices with the paper's sentences.
#include <fmt/format.h>

#include <cmath>

#include "engine/action_rule.hpp"
#include "engine/builtin_kernels.hpp"
#include "engine/experiment.hpp"
#include "engine/expert.hpp"
#include "inference/em.hpp"
#include "inference/finite_gibbs.hpp"
#include "inference/ifsc_posterior.hpp"
#include "inference/ipomdp_posterior.hpp"
#include "engine/registry.hpp"
#include "engine/ipomdp_settings.hpp"
#include "engine/option_schema.hpp"
#include "engine/prior_params.hpp"
#include "stdlib/cassandra.hpp"
#include "stdlib/domains/builtin.hpp"
#include "inference/planning/cross_entropy_search.hpp"
#include "stdlib/simulators/motor_primitives.hpp"
#include "stdlib/simulators/snake.hpp"
#include "stdlib/simulators/snake_rrt.hpp"

namespace ppi {
namespace {

// ---- small builders ---------------------------------------------------------------------------

Entry entry(std::string name, std::string doc, std::vector<Param> params = {}, std::string example = {}) {
  Entry e;
  e.name = std::move(name);
  e.doc = std::move(doc);
  e.params = std::move(params);
  e.example = std::move(example);
  return e;
}

Param scale_param(std::string doc) {
  return Param::real("scale", std::move(doc)).at_least(0).or_schedule().defaults_to(1.0);
}

// ---- the beam-sampler kernels (world model and iFSC) ------------------------------------------

/// The most states a sampler may hold in dense K × K rows from the start: 2000² doubles are 32 MB
/// per input; more is refused by the checker instead of by running out of memory.
constexpr int kMaxDenseStates = 2000;

}  // namespace

const OptionSchema<IpomdpOptions>& ipomdp_schema() {
  static const OptionSchema<IpomdpOptions> schema = [] {
    OptionSchema<IpomdpOptions> s{IpomdpOptions{}};
    const BeamSamplerOptions& w = s.defaults().sampler;
    s.custom(concentration_param("alpha", "α0, concentration of every transition row around β (the paper gives no value: ppi samples it)", w.alpha0),
             [](const ResolvedCall& c, IpomdpOptions& o) { o.sampler.alpha0 = to_concentration(c.at("alpha")); });
    s.custom(concentration_param("gamma", "γ, concentration of the top-level state weights β (the paper gives no value: ppi samples it)", w.gamma),
             [](const ResolvedCall& c, IpomdpOptions& o) { o.sampler.gamma = to_concentration(c.at("gamma")); });
    s.custom(dirichlet_param("observations", "H_o, symmetric Dirichlet of the observation rows", w.channel_prior(kObservationChannel)),
             [](const ResolvedCall& c, IpomdpOptions& o) {
               o.sampler.emission_prior.resize(2, 1.0);
               o.sampler.emission_prior[kObservationChannel] = to_dirichlet(c.at("observations"));
             });
    s.custom(dirichlet_param("rewards", "H_r, symmetric Dirichlet of the reward-symbol rows", w.channel_prior(kRewardChannel)),
             [](const ResolvedCall& c, IpomdpOptions& o) {
               o.sampler.emission_prior.resize(2, 1.0);
               o.sampler.emission_prior[kRewardChannel] = to_dirichlet(c.at("rewards"));
             });
    s.integer("initial_states", &IpomdpOptions::initial_states,
              "K0 of the random initialisation; 0: the sampler's default (the beam sampler " + std::to_string(w.initial_states) +
                  ", the weak limit every state of its truncation)")
        .range(0, kMaxDenseStates);
    s.integer("max_states", [](IpomdpOptions& o) -> int& { return o.sampler.max_states; },
              "K_max guard of the beam sampler's extension step")
        .range(1, 1000000);
    s.word("sampler", &IpomdpOptions::kernel, world_kernel_names(), [](WorldKernel k) { return to_string(k); }, parse_world_kernel,
           "the posterior's MCMC kernel: the beam sampler, or blocked Gibbs on the weak-limit truncation of the same prior");
    s.integer("truncation", &IpomdpOptions::truncation,
              "sampler = weak_limit: the number of states of the truncation (≥ 2× the states expected; "
              "memory grows as K²: 32 MB per action at the largest)")
        .range(1, kMaxDenseStates);
    s.integer("split_merge", &IpomdpOptions::split_merge,
              "sampler = weak_limit: split–merge proposals per sweep (Jain & Neal's restricted Gibbs launch)")
        .range(0, 100000);
    s.integer("replicas", [](IpomdpOptions& o) -> int& { return o.tempering.replicas; },
              "sampler = weak_limit: parallel-tempering replicas (1: none); each costs a chain's sweeps")
        .range(1, 64);
    s.real("hottest", [](IpomdpOptions& o) -> double& { return o.tempering.hottest; },
           "sampler = weak_limit, replicas > 1: the hottest replica's likelihood power (the ladder is geometric from 1)")
        .range(1e-6, 1.0);
    return s;
  }();
  return schema;
}

namespace {

/// The world-model posterior's settings from an `ipomdp(...)` call.
IpomdpOptions ipomdp_options_of(const ResolvedCall& prior) { return ipomdp_schema().decode(prior); }

std::unique_ptr<PriorKernel> make_sample_world(const ResolvedCall& prior) { return weak_limit_world_kernel(ipomdp_options_of(prior)); }
std::unique_ptr<PriorKernel> make_beam_world(const ResolvedCall& prior) { return beam_world_kernel(ipomdp_options_of(prior)); }

std::unique_ptr<PriorKernel> make_beam_policy(const ResolvedCall& prior) {
  BeamSamplerOptions o = ifsc_default_options();
  o.alpha0 = to_concentration(prior.at("alpha"));
  o.gamma = to_concentration(prior.at("gamma"));
  o.emission_prior.assign(1, to_dirichlet(prior.at("actions")));
  o.initial_states = static_cast<int>(prior.integer("initial_nodes"));
  o.max_states = static_cast<int>(prior.integer("max_nodes"));
  PriorTailOptions tail;
  tail.horizon = static_cast<int>(prior.integer("horizon"));
  tail.tolerance = prior.number("tolerance");
  tail.max_added = static_cast<int>(prior.integer("tail_nodes"));
  return std::make_unique<BeamKernel>(o, tail);
}

/// The finite priors' kernel: world-model layout (finite: transitions, observations, rewards) or
/// policy layout (finite_fsc: transitions, actions), by which parameters the call has.
std::unique_ptr<PriorKernel> make_gibbs_finite(const ResolvedCall& prior) {
  FiniteGibbsOptions o;
  const bool world = prior.find("states") != nullptr;
  o.states = static_cast<int>(prior.integer(world ? "states" : "nodes"));
  o.transitions = to_dirichlet(prior.at("transitions"));
  o.start = o.transitions;
  if (world)
    o.emission_prior = {to_dirichlet(prior.at("observations")), to_dirichlet(prior.at("rewards"))};
  else
    o.emission_prior = {to_dirichlet(prior.at("actions"))};
  if (o.states < 1)
    throw std::invalid_argument(fmt::format("{}: the number of {} is not resolved (0 stands for min(25, |S|))", prior.entry,
                                            world ? "states" : "nodes"));
  return std::make_unique<FiniteGibbsKernel>(o);
}

// ---- environments -----------------------------------------------------------------------------

std::string spec_name(std::string name) {
  for (char& c : name)
    if (c == '-') c = '_';
  return name;
}

void register_snake(Registry& r);

void register_environments(Registry& r) {
  for (const domains::BuiltinInfo& info : domains::builtin_problems()) {
    Entry e = entry(spec_name(info.name), info.description);
    e.details = fmt::format("{}. The same problem as `builtin:{}` on the command line.", info.source, info.name);
    for (const domains::BuiltinParam& bp : info.params) {
      if (!bp.choices.empty())
        e.params.push_back(Param::word(bp.name, bp.choices, bp.help).defaults_to(Value::of_word(bp.default_value)));
      else
        e.params.push_back(Param::integer(bp.name, bp.help).range(bp.min, bp.max).defaults_to(std::stod(bp.default_value)));
    }
    const auto canonical = [name = info.name](const ResolvedCall& c) {
      std::map<std::string, std::string> values;
      for (const Argument& a : c.args)
        values[a.name] = a.value.type == Value::Type::word ? a.value.text : std::to_string(c.integer(a.name));
      return values;
    };
    e.validate = [name = info.name, canonical](const ResolvedCall& c) {
      std::vector<Problem> out;
      if (std::string why = domains::builtin_constraint_error(name, canonical(c)); !why.empty()) out.push_back({"", why});
      return out;
    };
    e.environment().make = [name = info.name, canonical](const ResolvedCall& c) { return domains::make_builtin(name, canonical(c)); };
    e.environment().episode_end = [name = info.name](const ResolvedCall&, const Pomdp& pomdp, EpisodeEndRule rule) {
      return domains::builtin_episode_end(name, pomdp, rule);
    };
    e.example = info.params.empty() ? fmt::format("environment t = {};", e.name)
                                    : fmt::format("environment t = {}({} = {});", e.name, info.params[0].name,
                                                  info.params[0].default_value);
    r.register_environment(std::move(e));
  }
  Entry file = entry("pomdp", "a problem read from a Cassandra .POMDP file",
                     {Param::path("file", "the file: relative to the spec, then the --problems directories, then "
                                          "$PPI_PROBLEM_PATH")
                          .require()},
                     "environment tiger = pomdp(\"tiger.95.POMDP\");");
  file.details = "The whole Cassandra format is read (docs/formats.md); errors carry file:line:col.";
  file.environment().make = [](const ResolvedCall& c) {
    const Value& f = c.at("file");
    return read_cassandra_file(f.path.empty() ? f.text : f.path);
  };
  r.register_environment(std::move(file));
  register_snake(r);
}

void register_snake(Registry& r) {
  const simulators::SnakeWorldSettings d;
  Entry snake = entry(
      "snake", "the paper's snake robot: a Box2D chain of segments slithering along a twisty corridor (a simulator)",
      {Param::integer("segments", "rigid segments of the body (segments - 1 motorised joints)").range(2, 30).defaults_to(d.body.segments),
       Param::real("lateral_friction", "viscous ground friction across a segment, per kilogram (1/s)").at_least(0).defaults_to(d.body.lateral_friction),
       Param::real("longitudinal_friction", "viscous ground friction along a segment, per kilogram (1/s); below the lateral one the snake can slither")
           .at_least(0)
           .defaults_to(d.body.longitudinal_friction),
       Param::integer("turns", "right-angle turns of the corridor, alternately left and right").range(0, 12).defaults_to(d.turns),
       Param::real("piece", "metres of each straight piece of the corridor").range(1, 100).defaults_to(d.piece),
       Param::real("width", "metres between the corridor's walls").range(0.1, 10).defaults_to(d.width),
       Param::integer("primitives", "motor primitives, the agent's actions").range(2, 50).defaults_to(16),
       Param::word("motion", {"wave", "rrt"},
                   "where the primitives come from: wave takes the phases of a travelling wave; rrt clusters (k-means) the "
                   "actions of an RRT trajectory, as the paper derived them")
           .defaults_to(Value::of_word("wave")),
       Param::integer("rrt_iterations", "expansions of the RRT tree (motion = rrt)").range(100, 1000000).defaults_to(10000),
       Param::integer("rrt_seed", "the RRT's random seed (motion = rrt)").range(0, 4294967295LL).defaults_to(1),
       Param::real("amplitude", "the wave's joint amplitude (radians; motion = wave)").above(0).at_most(d.body.joint_limit).defaults_to(0.6),
       Param::real("waves", "waves along the body at once (motion = wave)").above(0).at_most(5).defaults_to(1),
       Param::real("control_period", "seconds of simulated time each action is held").above(0).at_most(5).defaults_to(d.body.control_period)},
      "environment robot = snake(turns = 2);\ninfer ipomdp;");
  snake.details = fmt::format(
      "Observations: the head's heading to the corridor (turned left, straight, turned right) times what is ahead (clear, a "
      "wall with more room left, a wall with more room right). Reward: the head's progress along the corridor's centre line "
      "in the step, in centimetres, rounded to {} and clamped to [{}, {}]. docs/simulators.md.",
      d.reward_step, d.reward_low, d.reward_high);
  // The settings without their primitives (what validation needs: the RRT is not grown to check a spec).
  const auto settings_of = [](const ResolvedCall& c) {
    simulators::SnakeWorldSettings s;
    s.body.segments = static_cast<int>(c.integer("segments"));
    s.body.lateral_friction = c.number("lateral_friction");
    s.body.longitudinal_friction = c.number("longitudinal_friction");
    s.body.control_period = c.number("control_period");
    s.turns = static_cast<int>(c.integer("turns"));
    s.piece = c.number("piece");
    s.width = c.number("width");
    s.primitives = simulators::serpenoid_primitives(s.body.segments - 1, static_cast<int>(c.integer("primitives")),
                                                    c.number("amplitude"), c.number("waves"));
    return s;
  };
  const auto world_of = [settings_of](const ResolvedCall& c) {
    simulators::SnakeWorldSettings s = settings_of(c);
    if (c.word("motion") == "rrt") {
      simulators::RrtSettings rrt;
      rrt.iterations = c.integer("rrt_iterations");
      rrt.seed = static_cast<std::uint32_t>(c.integer("rrt_seed"));
      s.primitives = simulators::cluster_primitives(simulators::rrt_trajectory(s, rrt).actions, static_cast<int>(c.integer("primitives"))).primitives;
    }
    return s;
  };
  snake.validate = [settings_of](const ResolvedCall& c) {
    std::vector<Problem> out;
    try {
      settings_of(c).validate();
    } catch (const std::invalid_argument& e) {
      out.push_back({"", e.what()});
    }
    return out;
  };
  snake.environment().simulator = [world_of](const ResolvedCall& c, EpisodeEndRule rule) {
    return std::make_shared<const simulators::SnakeWorld>(world_of(c), rule != EpisodeEndRule::cap);
  };
  r.register_environment(std::move(snake));
}

// ---- experts ----------------------------------------------------------------------------------

void register_experts(Registry& r) {
  Entry optimal = entry("optimal", "the optimal policy of the true problem, from a planner, acted greedily or by carrying out its plans",
                        {Param::reference("environment", EntryKind::environment, "the problem the expert knows")
                             .defaults_to_declaration(),
                         Param::entry("planner", {EntryKind::planner}, "how the expert plans (by default PBVI on the true problem)")
                             .defaults_to(Value::of_call(call_of(EntryKind::planner, "pbvi", {}))),
                         Param::word("act", {"greedy", "plan"},
                                     "greedy: the action of the best alpha vector at every step; plan: carry out the plan of the "
                                     "best vector, choosing again when it runs out (PBVI only; earns the vectors' value at b0)")
                             .defaults_to(Value::of_word("greedy"))},
                        "expert demo = optimal(tiger, pbvi(beliefs = 500, backups = 25), act = plan);");
  optimal.validate = [](const ResolvedCall& c) {
    std::vector<Problem> out;
    if (c.word("act") == "plan" && c.call("planner").entry != "pbvi")
      out.push_back({"act", fmt::format("act = plan carries out PBVI's plans; the planner here is {}", c.call("planner").entry)});
    return out;
  };
  optimal.expert().make = optimal_expert;
  optimal.expert().plans_in_model = true;
  r.register_expert(std::move(optimal));
  Entry policy_file = entry("policy_file", "a saved policy (alpha vectors, a controller or QMDP), as `ppi solve --out` writes it",
                            {Param::path("file", "the policy document (JSON), relative to the spec").require()},
                            "expert given = policy_file(\"expert_policy.json\");");
  policy_file.expert().make = policy_file_expert;
  r.register_expert(std::move(policy_file));
  Entry epsilon_greedy = entry("epsilon_greedy", "another expert that takes a uniformly random action with probability epsilon",
                               {Param::entry("expert", {EntryKind::expert}, "the expert whose actions are perturbed").require(),
                                Param::real("epsilon", "probability of a uniformly random action (any action)").range(0, 1).defaults_to(0.1)},
                               "expert noisy = epsilon_greedy(optimal(tiger), epsilon = 0.1);");
  epsilon_greedy.expert().make = perturbed_expert;
  r.register_expert(std::move(epsilon_greedy));
  Entry noisy = entry("noisy", "another expert whose action is replaced by a different, random one with a probability",
                      {Param::entry("expert", {EntryKind::expert}, "the expert whose actions are perturbed").require(),
                       Param::real("probability", "probability of replacing the action by a uniformly random other action")
                           .range(0, 1)
                           .defaults_to(0.1)},
                      "expert shaky = noisy(optimal(tiger), probability = 0.2);");
  noisy.expert().make = perturbed_expert;
  r.register_expert(std::move(noisy));

  const CrossEntropySettings ce;
  Entry cem = entry("cross_entropy",
                    "a controller learned in the world by the cross-entropy method: a reasonable but not optimal expert, "
                    "for worlds known only as simulators too",
                    {Param::integer("nodes", "controller nodes").range(1, 64).defaults_to(ce.nodes),
                     Param::integer("iterations", "rounds of sampling and refitting").range(1, 10000).defaults_to(ce.iterations),
                     Param::integer("population", "controllers sampled per round").range(2, 100000).defaults_to(ce.population),
                     Param::real("elite", "the fraction of each round kept to refit").above(0).at_most(1).defaults_to(ce.elite),
                     Param::integer("episodes", "episodes each controller is scored on").range(1, 10000).defaults_to(ce.episodes),
                     Param::integer("episode_cap", "steps per scoring episode").range(1, 1000000).defaults_to(ce.episode_cap),
                     Param::integer("seed", "the search's random seed").range(0, 4294967295LL).defaults_to(1)},
                    "expert demo = cross_entropy(nodes = 4, iterations = 20);");
  cem.details = fmt::format(
      "Each node's action and, per observation, its next node are independent categoricals; every round samples "
      "`population` deterministic controllers, scores each on the same `episodes` episodes, and moves the probabilities "
      "{} of the way to the best `elite` fraction's frequencies. The best controller of the last round demonstrates.",
      ce.smoothing);
  cem.expert().make = [](const ResolvedCall& c, const Registry&, const WorldSimulator& world, std::uint64_t) {
    CrossEntropySettings s;
    s.nodes = static_cast<int>(c.integer("nodes"));
    s.iterations = static_cast<int>(c.integer("iterations"));
    s.population = static_cast<int>(c.integer("population"));
    s.elite = c.number("elite");
    s.episodes = static_cast<int>(c.integer("episodes"));
    s.episode_cap = static_cast<int>(c.integer("episode_cap"));
    s.seed = static_cast<std::uint64_t>(c.integer("seed"));
    const auto found = std::make_shared<const CrossEntropyResult>(cross_entropy_search(world, s));
    Expert out;
    out.make_controller = [found] { return std::make_unique<FscController>(found->controller); };
    return out;
  };
  r.register_expert(std::move(cem));
  Entry none = entry("none", "no demonstrations: the agent learns from its own histories only (D_e is empty)", {},
                     "expert nobody = none;\ninfer ipomdp;");
  none.expert().no_demonstrations = true;
  r.register_expert(std::move(none));
}

// ---- priors -----------------------------------------------------------------------------------

void register_priors(Registry& r) {
  r.register_hyperprior(entry("gamma", "Gamma(shape, rate) on a concentration (mean shape / rate)",
                              {Param::real("shape", "shape k").above(0).defaults_to(1.0),
                               Param::real("rate", "rate θ⁻¹").above(0).defaults_to(1.0)},
                              "world M ~ ipomdp(alpha ~ gamma(1, 1));"));
  r.register_hyperprior(entry("dirichlet", "a symmetric Dirichlet(H, ..., H) on every row of a distribution",
                              {Param::real("concentration", "H, the same for every symbol").above(0).require()},
                              "world M ~ ipomdp(observations ~ dirichlet(0.1));"));
  r.register_hyperprior(entry("fixed", "a parameter held at one value (`x ~ fixed(v)` is the same as `x = v`)",
                              {Param::real("value", "the value; checked against the parameter's range").require()},
                              "policy pi ~ ifsc(alpha ~ fixed(1.5));"));

  Entry ipomdp = entry(
      "ipomdp", "the infinite POMDP: an HDP-IOHMM over world models with unboundedly many states (Doshi-Velez 2009)",
      ipomdp_schema().params(),
      "world M ~ ipomdp(alpha ~ gamma(1, 1), gamma ~ gamma(1, 1), observations ~ dirichlet(0.1), rewards ~ dirichlet(0.1));");
  ipomdp.factor().kernels = {{"posterior", "sample_world"}};
  ipomdp.factor().kernel_picks = {{"posterior", {"sampler", {{"weak_limit", "sample_world"}, {"beam", "beam_world"}}}}};
  ipomdp.validate = [](const ResolvedCall& c) {  // the sampler's moves must fit together (IpomdpOptions::validate)
    std::vector<Problem> out;
    const IpomdpOptions o = ipomdp_options_of(c);
    try {
      o.validate();
    } catch (const std::invalid_argument& e) {
      const bool start = o.kernel == WorldKernel::weak_limit ? o.initial_states > o.truncation
                                                              : o.beam_options().initial_states > o.sampler.max_states;
      const char* param = start ? "initial_states" : o.split_merge > 0 ? "split_merge" : "replicas";
      out.push_back({param, e.what()});
    }
    return out;
  };
  r.register_world_prior(std::move(ipomdp));

  Entry finite = entry("finite", "a world model with a fixed number of states and Dirichlet rows",
                       {Param::integer("states", "K, the number of states; 0: min(25, |S|) of the environment (the paper's EM baseline)")
                            .range(0, kMaxDenseStates)
                            .defaults_to(0)
                            .sized_by_environment(25),
                        dirichlet_param("transitions", "symmetric Dirichlet of the transition rows", 1.0),
                        dirichlet_param("observations", "symmetric Dirichlet of the observation rows", 1.0),
                        dirichlet_param("rewards", "symmetric Dirichlet of the reward-symbol rows", 0.1)},
                       "world F ~ finite(states = 2);\ninfer em;");
  finite.factor().kernels = {{"posterior", "gibbs_finite"}, {"em", "baum_welch"}};
  r.register_world_prior(std::move(finite));

  const BeamSamplerOptions p = ifsc_default_options();
  const PriorTailOptions t = ifsc_default_tail();
  Entry ifsc = entry(
      "ifsc", "the infinite finite-state controller: the iPOMDP with observations in and actions out (paper §3.1)",
      {concentration_param("alpha", "α_π, concentration of every node-transition row (as the world model's α0)", p.alpha0),
       concentration_param("gamma", "γ_π, concentration of the top-level node weights (as the world model's γ)", p.gamma),
       dirichlet_param("actions", "H_a, symmetric Dirichlet of each node's action distribution (small: nearly deterministic nodes)", p.channel_prior(0)),
       Param::integer("initial_nodes", "K0 of the random initialisation").range(1, 10000).defaults_to(p.initial_states),
       Param::integer("max_nodes", "K_max guard of the beam sampler's extension step").range(1, 1000000).defaults_to(p.max_states),
       Param::integer("horizon",
                      "steps over which a policy sample behaves as a draw from the prior: nodes are drawn from the prior's "
                      "tail until a run this long reaches an undrawn node with probability at most `tolerance`; 0: no nodes "
                      "beyond the sampler's (with no expert data, one node of uniform actions)")
           .range(0, 100000)
           .defaults_to(t.horizon),
       Param::real("tolerance", "bound on the chance that a run of `horizon` steps reaches a node the policy sample does not hold")
           .above(0)
           .at_most(1)
           .defaults_to(t.tolerance),
       Param::integer("tail_nodes", "at most this many nodes drawn from the prior's tail per policy sample")
           .range(0, kMaxDenseStates)
           .defaults_to(t.max_added)},
      "policy pi ~ ifsc(alpha ~ gamma(1, 1), gamma ~ gamma(1, 1), actions ~ dirichlet(0.1));");
  ifsc.factor().kernels = {{"posterior", "beam_policy"}};
  r.register_policy_prior(std::move(ifsc));

  Entry finite_fsc = entry("finite_fsc", "a controller with a fixed number of nodes and Dirichlet rows",
                           {Param::integer("nodes", "the number of controller nodes").range(1, 10000).require(),
                            dirichlet_param("transitions", "symmetric Dirichlet of the node-transition rows", 1.0),
                            dirichlet_param("actions", "symmetric Dirichlet of each node's action distribution", p.channel_prior(0))},
                           "policy pi ~ finite_fsc(nodes = 10);");
  finite_fsc.factor().kernels = {{"posterior", "gibbs_finite"}};
  r.register_policy_prior(std::move(finite_fsc));

  Entry uniform = entry("uniform", "every policy equally likely: the graphical model of Fig. 1(a), approach #1", {},
                        "policy pi ~ uniform;\ninfer weighted_plan;");
  uniform.factor().uniform = true;
  r.register_policy_prior(std::move(uniform));
}

// ---- couplings and schedules ------------------------------------------------------------------

void register_couplings(Registry& r) {
  Entry delta = entry("delta_plan", "f_M(π) = δ(π = plan(M)): the expert plays the plan of the true model (Eqs. 3, 6)", {},
                      "policy pi ~ uniform;\ncouple f(pi | M) = delta_plan();\ninfer weighted_plan;");
  delta.factor().kernels = {{"weight_plan", "importance_plan"}};
  r.register_coupling(std::move(delta));

  Entry exp_value = entry("exp_value", "f_M(π) ∝ exp{a·V(π | M)}: experts prefer policies of high value (Eq. 8; a = 1/τ, 1 as in the paper)",
                          {scale_param("a: 1 reproduces the paper's exp{V}; larger values sharpen the preference")},
                          "policy pi ~ ifsc();\ncouple f(pi | M) = exp_value(scale = 1);\ninfer weighted_policy;");
  exp_value.factor().kernels = {{"weight_policy", "weight_value"}, {"policy_step", "gibbs_policy"}, {"world_step", "mh_world"}};
  r.register_coupling(std::move(exp_value));

  Entry smoothed = entry("smoothed", "f_M(π) ∝ exp{−a·(V(π | M) − V(plan(M) | M))²}: a smoothed δ(plan(M)) (paper §3, approach #3, with the sign that makes it a smoothed delta)",
                         {scale_param("a: the temperature; as a grows f_M approaches δ(plan(M))")},
                         "schedule a = linear(from = 0.1, to = 10, sweeps = 500);\npolicy pi ~ ifsc();\ncouple f(pi | M) = smoothed(scale = a);");
  smoothed.factor().kernels = {{"policy_step", "gibbs_policy"}, {"world_step", "mh_world"}};
  r.register_coupling(std::move(smoothed));

  Entry counts = entry("counts", "f_M(π) as Dirichlet counts of plan(M) scaled by a, conjugate to the policy prior (Eq. 9; the counts are one BPI iteration from π in M)",
                       {scale_param("a: the weight of the counts of plan(M); as a grows f_M approaches δ(plan(M))")},
                       "schedule a = geometric(from = 0.1, to = 10, sweeps = 500);\npolicy pi ~ ifsc();\ncouple f(pi | M) = counts(scale = a);");
  counts.factor().kernels = {{"policy_step", "gibbs_policy"}, {"world_step", "mh_world"}};
  r.register_coupling(std::move(counts));
}

Param sweeps_param() {
  return Param::integer("sweeps", "the sweep at which the schedule reaches its end and is held").range(1, 1e9).defaults_to(500);
}

void register_schedules(Registry& r) {
  Entry constant = entry("constant", "a_k = value at every sweep",
                         {Param::real("value", "the scale").at_least(0).defaults_to(1.0)}, "schedule a = constant(value = 1);");
  constant.schedule().value = [](const ResolvedCall& c, long long) { return c.number("value"); };
  r.register_schedule(std::move(constant));

  Entry linear = entry("linear", "a_k from `from` to `to` in equal steps over `sweeps` sweeps, then held",
                       {Param::real("from", "a_1").at_least(0).defaults_to(0.1), Param::real("to", "a_k for k ≥ sweeps").at_least(0).defaults_to(10.0),
                        sweeps_param()},
                       "schedule a = linear(from = 0.1, to = 10, sweeps = 500);");
  linear.schedule().value = [](const ResolvedCall& c, long long k) {
    const double from = c.number("from"), to = c.number("to");
    const long long n = c.integer("sweeps");
    if (k >= n) return to;
    return from + (to - from) * static_cast<double>(k - 1) / static_cast<double>(n - 1);
  };
  r.register_schedule(std::move(linear));

  Entry geometric = entry("geometric", "a_k from `from` to `to` in equal ratios over `sweeps` sweeps, then held",
                          {Param::real("from", "a_1").above(0).defaults_to(0.1), Param::real("to", "a_k for k ≥ sweeps").above(0).defaults_to(10.0),
                           sweeps_param()},
                          "schedule a = geometric(from = 0.1, to = 10, sweeps = 500);");
  geometric.schedule().value = [](const ResolvedCall& c, long long k) {
    const double from = c.number("from"), to = c.number("to");
    const long long n = c.integer("sweeps");
    if (k >= n) return to;
    return from * std::pow(to / from, static_cast<double>(k - 1) / static_cast<double>(n - 1));
  };
  r.register_schedule(std::move(geometric));

  Entry exponential = entry("exponential", "a_k = from·exp(rate·(k − 1)) up to sweep `sweeps`, then held",
                            {Param::real("from", "a_1").above(0).defaults_to(0.1),
                             Param::real("rate", "growth per sweep (negative: decay)").range(-100, 100).defaults_to(0.01), sweeps_param()},
                            "schedule a = exponential(from = 0.1, rate = 0.01, sweeps = 500);");
  exponential.schedule().value = [](const ResolvedCall& c, long long k) {
    return c.number("from") * std::exp(c.number("rate") * static_cast<double>(std::min(k, c.integer("sweeps")) - 1));
  };
  exponential.validate = [](const ResolvedCall& c) {
    std::vector<Problem> out;
    const double end = c.number("from") * std::exp(c.number("rate") * static_cast<double>(c.integer("sweeps") - 1));
    if (!std::isfinite(end))
      out.push_back({"rate", fmt::format("exponential: a_k overflows before sweep {}; lower the rate or the sweeps", c.integer("sweeps"))});
    return out;
  };
  r.register_schedule(std::move(exponential));
}

// ---- planners ---------------------------------------------------------------------------------

const OptionSchema<PbviOptions>& pbvi_schema() {
  static const OptionSchema<PbviOptions> schema = [] {
    OptionSchema<PbviOptions> s{PbviOptions{}};
    s.integer("beliefs", &PbviOptions::beliefs, "size of the belief set expanded from b0 before the first backup").range(1, 10000000);
    s.integer("backups", &PbviOptions::backups, "backups; Γ_0 = the one-step rewards counts as the first").range(1, 1000000);
    s.real("tolerance", &PbviOptions::tolerance, "stop once no belief's value changes by more (0: run every backup)").at_least(0);
    s.word("expansion", &PbviOptions::expansion, belief_expansion_names(), [](BeliefExpansion e) { return to_string(e); },
           parse_belief_expansion, "belief set: farthest successor ≥ 0.05 away (L1) or Pineau et al.'s SSEA");
    s.real("prune", &PbviOptions::prune, "after each backup drop vectors costing ≤ prune·max|Γ| at every belief (0: keep all)")
        .at_least(0);
    s.word("init", &PbviOptions::init, pbvi_init_names(), [](PbviInit i) { return to_string(i); }, parse_pbvi_init,
           "Γ_0: the one-step rewards (V_Γ is the backups-step value) or the blind policies' values (V_Γ is a lower bound on V*)");
    return s;
  }();
  return schema;
}

const OptionSchema<BpiOptions>& bpi_schema() {
  static const OptionSchema<BpiOptions> schema = [] {
    OptionSchema<BpiOptions> s{default_bpi_options()};
    s.integer("iterations", &BpiOptions::iterations, "improvement sweeps (the paper: one per sampled model)").range(0, 1000000);
    s.integer("nodes", &BpiOptions::max_nodes, "node cap: of the policy graph BPI starts from in a plan chain, and of its escape step")
        .range(1, 100000);
    s.word("pool_seed", &BpiOptions::pool_seed, pool_seed_names(), [](PoolSeed p) { return to_string(p); }, parse_pool_seed,
           "columns a node's LP starts from besides each (a, o)'s best successor: its own support when no larger than a "
           "basic solution (sparse), or its whole support (always: on a controller drawn from a posterior, every column)");
    return s;
  }();
  return schema;
}

const OptionSchema<QmdpOptions>& qmdp_schema() {
  static const OptionSchema<QmdpOptions> schema = [] {
    OptionSchema<QmdpOptions> s{QmdpOptions{}};
    s.real("tolerance", &QmdpOptions::tolerance, "bound on the error of the MDP values").above(0);
    s.integer("iterations", &QmdpOptions::max_iterations, "cap on value-iteration sweeps").range(1, 100000000);
    return s;
  }();
  return schema;
}

void register_planners(Registry& r) {
  Entry pbvi = entry("pbvi", "point-based value iteration over a fixed belief set (Pineau, Gordon & Thrun 2003)", pbvi_schema().params(),
                     "plan pbvi(beliefs = 500, backups = 25);");
  pbvi.planner().make = [](const ResolvedCall& c) { return std::make_shared<const PbviPlanner>(pbvi_schema().decode(c)); };
  r.register_planner(std::move(pbvi));

  Entry bpi = entry("bpi",
                    "bounded policy iteration of a finite-state controller (Poupart & Boutilier 2003); in a plan chain it "
                    "starts from the policy graph of the vectors before it (else one blind node), as an expert's planner "
                    "from the policy graph of pbvi() with its defaults",
                    bpi_schema().params(), "plan bpi(iterations = 1);");
  bpi.planner().make = [](const ResolvedCall& c) { return std::make_shared<const BpiPlanner>(bpi_schema().decode(c)); };
  r.register_planner(std::move(bpi));

  Entry qmdp = entry("qmdp", "the QMDP approximation: Q of the underlying MDP, maximised under the belief", qmdp_schema().params(),
                     "plan qmdp();");
  qmdp.planner().make = [](const ResolvedCall& c) { return std::make_shared<const QmdpPlanner>(qmdp_schema().decode(c)); };
  r.register_planner(std::move(qmdp));
}

// ---- action rules -----------------------------------------------------------------------------

void register_action_rules(Registry& r) {
  Entry weighted = entry("weighted_sample", "draw a sample by its weight and take its preferred action (the paper's rule, §3.3)",
                         {Param::word("per", {"step", "episode"},
                                      "draw a new sample at every step (the literal reading), or once per episode and follow it")
                              .defaults_to(Value::of_word("step"))},
                         "experiment { act = weighted_sample(per = episode); }");
  weighted.action_rule().make = [](const ResolvedCall& c) { return std::make_shared<const WeightedSample>(c.word("per") == "episode"); };
  r.register_action_rule(std::move(weighted));
  Entry greedy = entry("greedy_mean", "the action with the best weighted mean score Σ_i w_i Q_i(b_i, a) (the test episodes' default)", {},
                       "experiment { test_act = greedy_mean; }");
  greedy.action_rule().make = [](const ResolvedCall&) { return std::make_shared<const GreedyMean>(); };
  r.register_action_rule(std::move(greedy));
  Entry epsilon = entry("epsilon_greedy", "greedy_mean, or a uniformly random action with probability epsilon",
                        {Param::real("epsilon", "probability of a uniformly random action").range(0, 1).defaults_to(0.1)},
                        "experiment { act = epsilon_greedy(epsilon = 0.1); }");
  epsilon.action_rule().make = [](const ResolvedCall& c) { return std::make_shared<const EpsilonGreedy>(c.number("epsilon")); };
  r.register_action_rule(std::move(epsilon));
  static const OptionSchema<ForwardSearchOptions> search_schema = [] {
    OptionSchema<ForwardSearchOptions> s{ForwardSearchOptions{}};
    s.integer("depth", &ForwardSearchOptions::depth, "D, the search depth (0: greedy on the weighted Q)").range(0, 20);
    s.integer("branching", &ForwardSearchOptions::branching, "K, observations drawn per node (and root repetitions)").range(1, 1000);
    return s;
  }();
  Entry search = entry("forward_search", "stochastic forward search over the weighted models (Doshi-Velez 2009)", search_schema.params(),
                       "experiment { act = forward_search(depth = 2, branching = 3); }");
  search.details = "Costs about (|A|·K)^D belief updates per model and step: use it on small problems.";
  search.action_rule().make = [](const ResolvedCall& c) { return std::make_shared<const ForwardSearch>(search_schema.decode(c)); };
  r.register_action_rule(std::move(search));
}

// ---- kernels ----------------------------------------------------------------------------------

void register_kernels(Registry& r) {
  Entry sample_world = entry("sample_world",
                           "sample the world model from its posterior p(M | D): blocked Gibbs on the weak-limit truncation "
                           "of the HDP (ipomdp(sampler = weak_limit), the default; parallel tempering with replicas > 1)");
  sample_world.example = "infer ipomdp;";
  sample_world.kernel().updates = "M";
  sample_world.kernel().given = "D_a, D_e^{o,r} (expert actions as inputs)";
  sample_world.kernel().make_prior = make_sample_world;
  r.register_kernel(std::move(sample_world));

  Entry beam_world = entry("beam_world",
                           "sample the world model from its posterior p(M | D) with the iPOMDP beam sampler "
                           "(Doshi-Velez 2009; ipomdp(sampler = beam))");
  beam_world.example = "world M ~ ipomdp(sampler = beam);\ninfer ipomdp;";
  beam_world.kernel().updates = "M";
  beam_world.kernel().given = "D_a, D_e^{o,r} (expert actions as inputs)";
  beam_world.kernel().make_prior = make_beam_world;
  r.register_kernel(std::move(beam_world));

  Entry beam_policy = entry("beam_policy", "beam-sample the expert's controller from p(π | D_e^a) (the iFSC beam sampler, paper §3.1)");
  beam_policy.example = "infer weighted_policy;";
  beam_policy.kernel().updates = "π_e";
  beam_policy.kernel().given = "D_e^a (observations as inputs)";
  beam_policy.kernel().make_prior = make_beam_policy;
  r.register_kernel(std::move(beam_policy));

  Entry gibbs_finite = entry("gibbs_finite", "Gibbs-sample a fixed-size Dirichlet IO-HMM: FFBS of the states, then conjugate rows");
  gibbs_finite.example = "world F ~ finite(states = 2);\ninfer ipomdp;";
  gibbs_finite.kernel().updates = "M or π_e";
  gibbs_finite.kernel().given = "its sequences";
  gibbs_finite.kernel().make_prior = make_gibbs_finite;
  r.register_kernel(std::move(gibbs_finite));

  Entry baum_welch = entry("baum_welch", "fit a finite world model by EM (Baum–Welch) with random restarts (paper §4)");
  baum_welch.example = "world F ~ finite(states = 2);\ninfer em;";
  baum_welch.kernel().updates = "M";
  baum_welch.kernel().given = "D_a, D_e^{o,r}";
  baum_welch.kernel().make = make_baum_welch;
  r.register_kernel(std::move(baum_welch));

  Entry importance_plan = entry("importance_plan", "weight each model by p(D_e^a | plan(M)), ε-soft greedy on its own belief track (Eq. 6)");
  importance_plan.example = "infer weighted_plan;";
  importance_plan.kernel().updates = "w(M)";
  importance_plan.kernel().given = "D_e^a, plan(M)";
  importance_plan.kernel().make = make_importance_plan;
  r.register_kernel(std::move(importance_plan));

  Entry weight_value = entry("weight_value", "weight each model by Σ_j exp{a·V(π_j | M)} over the policy samples (Eq. 8)");
  weight_value.example = "infer weighted_policy;";
  weight_value.kernel().updates = "w(M)";
  weight_value.kernel().given = "π_1..π_J, V(π_j | M)";
  weight_value.kernel().make = make_weight_value;
  r.register_kernel(std::move(weight_value));

  Entry gibbs_policy = entry("gibbs_policy", "Gibbs step for π | M: the policy posterior with a_k-scaled counts of one BPI iteration from π in M (Eq. 9)");
  gibbs_policy.example = "infer joint;";
  gibbs_policy.kernel().updates = "π_e";
  gibbs_policy.kernel().given = "D_e^a, f_M(π_e; a_k)";
  gibbs_policy.kernel().make = make_gibbs_policy;
  r.register_kernel(std::move(gibbs_policy));

  Entry mh_world = entry("mh_world", "MH step for M | π: propose from the pool of p(M | D) samples, accept by f_M'(π)/f_M(π) at a_k (Eq. 10)");
  mh_world.example = "infer joint;";
  mh_world.kernel().updates = "M";
  mh_world.kernel().given = "D, f_M(π_e; a_k)";
  mh_world.kernel().make = make_mh_world;
  r.register_kernel(std::move(mh_world));
}

// ---- approaches and the experiment ------------------------------------------------------------

std::vector<Param> sampling_settings() {
  const RunSchedule s;
  return {Param::integer("burnin", "sweeps before the first recorded sample").range(0, 1e9).defaults_to(s.burn_in),
          Param::integer("samples", "samples recorded per chain").range(1, 1e7).defaults_to(s.samples),
          Param::integer("thin", "sweeps between recorded samples").range(1, 1e7).defaults_to(s.thin),
          Param::integer("chains", "independent chains, each from its own random start").range(1, 1024).defaults_to(1),
          Param::word("warm_start", {"off", "on"},
                      "on: each update's chains continue from where the previous update's stopped, new episodes "
                      "appended (beyond the paper, which restarts from random points)")
              .defaults_to(Value::of_word("off"))};
}

const std::vector<StepInput> kWorldData = {StepInput::agent_data, StepInput::expert_observations};

StepTemplate step(KernelSource source, std::string role, StepTarget updates, std::vector<StepInput> given) {
  return {source, std::move(role), updates, std::move(given)};
}

void register_approaches(Registry& r) {
  Entry ipomdp = entry("ipomdp", "the iPOMDP baseline: world models from p(M | D); expert actions carry no information",
                       sampling_settings(), "infer ipomdp { burnin = 500; samples = 50; thin = 10; }");
  ipomdp.approach().paper = "the iPOMDP baseline (Doshi-Velez 2009)";
  ipomdp.approach().phases = {{"sweeps", PhaseRepeat::sweeps, {step(KernelSource::world_prior, "posterior", StepTarget::world, kWorldData)}}};
  ipomdp.approach().records = "M every `thin` sweeps after the burn-in, equal weights";
  r.register_approach(std::move(ipomdp));

  std::vector<Param> wp = sampling_settings();
  wp.push_back(Param::real("epsilon", "ε of the ε-soft greedy action likelihood of plan(M) (a deterministic plan would rule out every model at the expert's first deviation)").range(0, 1).defaults_to(0.05));
  Entry weighted_plan = entry("weighted_plan",
                              "approach #1: models from p(M | D), weighted by p(D_e^a | plan(M)) (uniform policy prior, Eq. 6)",
                              wp, "infer weighted_plan { burnin = 500; samples = 50; thin = 10; }");
  weighted_plan.approach().paper = "approach #1 (uniform policy prior, Bayesian RL with expert data)";
  weighted_plan.approach().policy = PolicyUse::uniform;
  weighted_plan.approach().default_policy = "uniform";
  weighted_plan.approach().default_coupling = [](const Registry& r, const ResolvedCall&) {
    return std::optional<ResolvedCall>(complete_call(r, EntryKind::coupling, "delta_plan"));
  };
  weighted_plan.approach().phases = {
      {"sweeps", PhaseRepeat::sweeps, {step(KernelSource::world_prior, "posterior", StepTarget::world, kWorldData)}},
      {"weights", PhaseRepeat::per_sample, {step(KernelSource::coupling, "weight_plan", StepTarget::weights, {StepInput::expert_actions, StepInput::plans})}}};
  weighted_plan.approach().records = "M every `thin` sweeps after the burn-in, weighted by p(D_e^a | plan(M))";
  r.register_approach(std::move(weighted_plan));

  Entry weighted_policy = entry("weighted_policy",
                                "approach #2: models from p(M | D) and policies from p(π | D_e^a), each model weighted by Σ_j exp{a·V(π_j | M)} (Eq. 8)",
                                sampling_settings(), "infer weighted_policy { burnin = 500; samples = 50; thin = 10; }");
  weighted_policy.approach().paper = "approach #2 (policy priors with model-based inference)";
  weighted_policy.approach().policy = PolicyUse::sampled;
  weighted_policy.approach().default_policy = "ifsc";
  weighted_policy.approach().default_coupling = [](const Registry& r, const ResolvedCall&) {
    return std::optional<ResolvedCall>(complete_call(r, EntryKind::coupling, "exp_value"));
  };
  weighted_policy.approach().phases = {
      {"sweeps",
       PhaseRepeat::sweeps,
       {step(KernelSource::world_prior, "posterior", StepTarget::world, kWorldData), step(KernelSource::policy_prior, "posterior", StepTarget::policy, {StepInput::expert_actions})}},
      {"weights", PhaseRepeat::per_sample, {step(KernelSource::coupling, "weight_policy", StepTarget::weights, {StepInput::policy_samples, StepInput::coupling})}}};
  weighted_policy.approach().records = "M every `thin` sweeps after the burn-in, weighted by Σ_j f_M(π_j)";
  r.register_approach(std::move(weighted_policy));

  std::vector<Param> js = sampling_settings();
  js.push_back(Param::integer("pool", "P, the world-model samples the MH step proposes from (at least 50, so that the pool stands in for the world-model posterior)").range(1, 1e6).defaults_to(50));
  js.push_back(Param::integer("policy_sweeps", "R_π, iFSC beam iterations per Gibbs step").range(1, 1000).defaults_to(1));
  // Acting with the recorded models: acting with the recorded controllers traps tiger trials in
  // always-listen before the expert has shown much (measured); the recorded models do not.
  js.push_back(Param::word("act_with", {"models", "policies"},
                           "act with the recorded world models (planned) or the recorded controllers (each tracking its node)")
                   .defaults_to(Value::of_word("models")));
  Entry joint = entry("joint",
                      "approach #3: alternate a Gibbs step for π | M and an MH step for M | π, tempered by a schedule (Eqs. 9–10)",
                      js, "infer joint { burnin = 500; samples = 50; thin = 10; }");
  joint.approach().paper = "approach #3 (joint model-policy inference)";
  joint.approach().policy = PolicyUse::sampled;
  joint.approach().default_policy = "ifsc";
  joint.approach().default_coupling = [](const Registry& r, const ResolvedCall& settings) {
    // The tempering schedule: geometric from 0.1 to 10 over the burn-in, then constant.
    const Value schedule = Value::of_call(complete_call(r, EntryKind::schedule, "geometric",
                                                        {{"sweeps", Value::of_integer(std::max<long long>(1, settings.integer("burnin")))}}));
    return std::optional<ResolvedCall>(complete_call(r, EntryKind::coupling, "counts", {{"scale", schedule}}));
  };
  joint.approach().phases = {
      {"pool", PhaseRepeat::pool, {step(KernelSource::world_prior, "posterior", StepTarget::world, kWorldData)}},
      {"sweeps",
       PhaseRepeat::sweeps,
       {step(KernelSource::coupling, "policy_step", StepTarget::policy, {StepInput::expert_actions, StepInput::coupling}),
        step(KernelSource::coupling, "world_step", StepTarget::world, {StepInput::agent_data, StepInput::expert_observations, StepInput::coupling})}}};
  joint.approach().requires_roles = {{KernelSource::policy_prior, "posterior"}};
  joint.approach().records = "(M, π_e) every `thin` sweeps after the burn-in";
  r.register_approach(std::move(joint));

  Entry em = entry("em", "the EM baseline: a finite world model fit by Baum–Welch, retrained from random starts at every update",
                   em_schema().params(),
                   "world F ~ finite(states = 2);\ninfer em { iterations = 100; restarts = 5; }");
  em.approach().paper = "the EM baseline (Baum–Welch, paper §4)";
  em.approach().default_world = "finite";  // `infer em;` alone fits the paper's EM baseline
  em.approach().phases = {{"fit", PhaseRepeat::fit, {step(KernelSource::world_prior, "em", StepTarget::world, kWorldData)}}};
  em.approach().records = "the fitted M";
  r.register_approach(std::move(em));
}

/// Checks expert_probability ∈ [0, 1] for every n in 0..N (at most ~10^5 evenly spread n when N
/// is larger, always including 0 and N) and expert_until ∈ [0, N].
std::vector<Problem> check_experiment(const ResolvedCall& c) {
  std::vector<Problem> out;
  const long long N = c.integer("iterations");
  if (c.integer("update_every") > N)
    out.push_back({"update_every", fmt::format("update_every = {} exceeds iterations = {}: there would be no update", c.integer("update_every"), N)});
  const auto formula_of = [&](std::string_view name) {
    const Value& v = c.at(name);
    return v.type == Value::Type::formula ? *v.formula : Formula::constant(v.number());
  };
  const Formula p = formula_of("expert_probability");
  const long long step = std::max<long long>(1, N / 100000);
  for (long long n = 0;; n = std::min(N, n + step)) {
    const double v = p.evaluate({{"n", static_cast<double>(n)}, {"N", static_cast<double>(N)}});
    if (!(v >= 0 && v <= 1)) {
      out.push_back({"expert_probability",
                     fmt::format("expert_probability must be a probability for every n in 0..N; at n = {} (N = {}) it is {}", n, N,
                                 format_number(v))});
      break;
    }
    if (n == N) break;
  }
  const double until = formula_of("expert_until").evaluate({{"N", static_cast<double>(N)}});
  if (!(until >= 0 && until <= static_cast<double>(N)))
    out.push_back({"expert_until", fmt::format("expert_until must lie in [0, N]; it is {} with N = {}", format_number(until), N)});
  return out;
}

void register_experiment(Registry& r) {
  Entry e = entry("experiment", "the protocol of the paper's §4: trials, interactions, updates, episodes, when the expert is asked",
                  protocol_schema().params(), "experiment { trials = 10; iterations = 2500; expert_probability = 0.5 * n / N; }");
  e.validate = check_experiment;
  r.register_settings(std::move(e));
}

}  // namespace

void register_builtins(Registry& registry) {
  register_environments(registry);
  register_experts(registry);
  register_priors(registry);
  register_couplings(registry);
  register_schedules(registry);
  register_planners(registry);
  register_action_rules(registry);
  register_kernels(registry);
  register_approaches(registry);
  register_experiment(registry);
}

}  // namespace ppi
