#pragma once
// The registry: ONE table of everything a spec can name — environments, experts, world-model
// and policy priors, hyperpriors, couplings, schedules, planners, inference approaches, the
// `experiment` settings and the kernels the inference programs are made of. Each entry is a name,
// a one-line doc, a declared parameter signature (name, type, range, default, required, doc) and
// the factory the runtime uses. The checker (lang/check), `ppi kernels`, "did you mean", the
// generated reference of docs/language.md and the inference-program builder all read this table;
// nothing else knows which names exist.
//
// Built-ins are added by register_builtins(); a user kernel is added through exactly the same
// register_... calls, either from their own executable linking ppi::ppi or from a plugin loaded
// with `--plugin` (engine/plugin.hpp). There are no special cases for built-ins.
//
// A Registry is an ordinary object. The only shared instance is default_registry(): the
// built-ins, constructed on first use and immutable afterwards (safe to read from any thread).
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <stdexcept>
#include <string_view>
#include <variant>
#include <vector>

#include "runtime/episode_end.hpp"
#include "runtime/pomdp.hpp"

namespace ppi {

// What the entries' factories make: declared here, defined by the layers below (a spec's front end
// compiles against the registry without the samplers' and planners' headers).
class PriorKernel;  // inference/prior_chain.hpp
class Planner;      // inference/planning/planner.hpp
struct Expert;      // engine/expert.hpp
class WorldSimulator;  // runtime/world_simulator.hpp
class ActionRule;   // engine/action_rule.hpp
class Registry;

// ---- kinds ------------------------------------------------------------------------------------

enum class EntryKind {
  environment,   ///< the world the agent acts in (`tiger`, `rocksample(n = 4, k = 4)`, `pomdp("f")`)
  expert,        ///< how demonstrations are produced
  world_prior,   ///< g_M
  policy_prior,  ///< g_π
  hyperprior,    ///< a distribution on a prior's parameter (`alpha ~ gamma(1, 1)`)
  coupling,      ///< f_M(π)
  schedule,      ///< a temperature a_k over sweeps
  planner,       ///< solves a sampled model
  action_rule,   ///< how the agent picks its action from its weighted samples
  approach,      ///< the `infer` choice; its parameters are the block's settings
  settings,      ///< a settings block (`experiment`)
  kernel,        ///< one step of an inference program
};

/// Every kind, in the order of the reference documentation.
inline constexpr EntryKind kEntryKinds[] = {EntryKind::environment, EntryKind::expert,   EntryKind::world_prior,
                                            EntryKind::policy_prior, EntryKind::hyperprior, EntryKind::coupling,
                                            EntryKind::schedule,    EntryKind::planner,  EntryKind::action_rule, EntryKind::approach,
                                            EntryKind::settings,    EntryKind::kernel};

/// "world-model prior", "planner", ... (for messages).
std::string_view kind_name(EntryKind kind);
/// "world-model priors", ...
std::string_view kind_plural(EntryKind kind);
/// "world_prior", ... (JSON and anchors).
std::string_view kind_id(EntryKind kind);

// ---- checked values ---------------------------------------------------------------------------

struct ResolvedCall;
struct Formula;
class Registry;

/// A value after checking: typed, constant-folded, every default filled in.
struct Value {
  enum class Type {
    integer,    ///< a whole number
    real,       ///< a finite number
    text,       ///< a string (`path` holds the resolved file when the parameter names a file)
    word,       ///< one of a parameter's choices, written as a bare name (`colours = cell`)
    call,       ///< a registry entry applied to its arguments; `prior` when written `name ~ call`
    reference,  ///< the name of a declaration (`scale = a` names `schedule a`)
    formula,    ///< an arithmetic expression in protocol variables (`0.5 * n / N`)
  };
  Type type = Type::real;
  long long integer = 0;
  double real = 0;
  std::string text;  ///< text, word, or the referenced declaration's name
  std::string path;  ///< text naming a file: where it was found (not part of equality)
  EntryKind ref_kind = EntryKind::schedule;
  bool prior = false;
  std::shared_ptr<const ResolvedCall> call;
  std::shared_ptr<const Formula> formula;

  static Value of_integer(long long v);
  static Value of_real(double v);
  static Value of_text(std::string v);
  static Value of_word(std::string v);
  static Value of_call(ResolvedCall c, bool prior = false);
  static Value of_reference(EntryKind kind, std::string name);
  static Value of_formula(Formula f);

  bool is_number() const { return type == Type::integer || type == Type::real; }
  /// The number of an integer or real value (std::logic_error otherwise).
  double number() const;
  friend bool operator==(const Value& a, const Value& b);
};

/// An arithmetic expression over named variables, constants folded.
struct Formula {
  enum class Op { number, variable, add, sub, mul, div, pow, neg };
  Op op = Op::number;
  double value = 0;      ///< Op::number
  std::string variable;  ///< Op::variable
  std::vector<Formula> operands;

  static Formula constant(double v);
  static Formula var(std::string name);
  static Formula apply(Op op, std::vector<Formula> operands);

  bool is_constant() const { return op == Op::number; }
  bool depends_on(std::string_view name) const;
  /// Evaluates with `variables` bound; std::out_of_range for an unbound variable. May return a
  /// non-finite number (1 / n at n = 0): callers check.
  double evaluate(const std::map<std::string, double, std::less<>>& variables) const;
  friend bool operator==(const Formula& a, const Formula& b);
};

struct Argument {
  std::string name;
  Value value;
  bool defaulted = false;  ///< filled in from the signature, not written in the spec
  friend bool operator==(const Argument& a, const Argument& b) { return a.name == b.name && a.value == b.value; }
};

/// A registry entry applied to a complete argument list, in the order of its signature.
struct ResolvedCall {
  EntryKind kind = EntryKind::environment;
  std::string entry;
  std::vector<Argument> args;

  const Argument* find(std::string_view name) const;
  /// The argument `name`; std::out_of_range names it when absent (a bug: checked calls are complete).
  const Value& at(std::string_view name) const;
  long long integer(std::string_view name) const;
  /// The integer argument `name`, or `fallback` when the call has no integer argument of that name
  /// (an approach's settings hold only the settings the approach declares).
  long long integer_or(std::string_view name, long long fallback) const;
  double number(std::string_view name) const;
  const std::string& word(std::string_view name) const;
  const std::string& text(std::string_view name) const;
  const ResolvedCall& call(std::string_view name) const;
  friend bool operator==(const ResolvedCall& a, const ResolvedCall& b) {
    return a.kind == b.kind && a.entry == b.entry && a.args == b.args;
  }
};

/// .ppl text of a value / call, in the layout of lang::format_expr (every argument named):
/// `pbvi(beliefs = 500, backups = 25, tolerance = 0)`, `alpha ~ gamma(shape = 1, rate = 1)`.
std::string format_value(const Value& v);
std::string format_call(const ResolvedCall& c);
/// A number as .ppl text: integers without a point, reals in their shortest round-trip form.
std::string format_number(double v);

// ---- signatures -------------------------------------------------------------------------------

enum class ParamType {
  integer,    ///< a whole number in [min, max]
  real,       ///< a number in the range
  text,       ///< a string
  path,       ///< a string naming a file: resolved relative to the spec, then the problem search path
  word,       ///< one of `choices`, written as a bare name
  entry,      ///< a call of an entry of one of `kinds` (or a reference to a declaration of that kind)
  reference,  ///< the name of a declaration of `kinds.front()`
  formula,    ///< an arithmetic expression in `variables`
};

/// One parameter of an entry's signature. Build with the static constructors and the chained
/// setters: `Param::integer("beliefs", "...").at_least(1).defaults_to(500)`.
struct Param {
  std::string name;
  ParamType type = ParamType::real;
  std::string doc;
  std::optional<Value> default_value;  ///< none and !required: filled by default_is_declaration
  bool required = false;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;
  std::vector<std::string> choices;    ///< word
  std::vector<EntryKind> kinds;        ///< entry / reference; for integer and real: calls and
                                       ///< references of these kinds are accepted too (a scale)
  std::vector<std::string> priors;     ///< integer / real: hyperprior entries allowed after '~'
  std::vector<std::string> variables;  ///< formula: the names it may use
  bool default_is_declaration = false; ///< reference: defaults to the spec's declaration of that kind
  int environment_cap = 0;             ///< integer: 0 means min(environment_cap, |S| of the environment)

  static Param integer(std::string name, std::string doc);
  static Param real(std::string name, std::string doc);
  static Param text(std::string name, std::string doc);
  static Param path(std::string name, std::string doc);
  static Param word(std::string name, std::vector<std::string> choices, std::string doc);
  static Param entry(std::string name, std::vector<EntryKind> kinds, std::string doc);
  static Param reference(std::string name, EntryKind kind, std::string doc);
  static Param formula(std::string name, std::vector<std::string> variables, std::string doc);

  Param& range(double lo, double hi);    ///< lo ≤ x ≤ hi
  Param& at_least(double lo);            ///< x ≥ lo
  Param& above(double lo);               ///< x > lo
  Param& at_most(double hi);             ///< x ≤ hi
  Param& defaults_to(Value v);
  Param& defaults_to(double v);          ///< of_integer for integer parameters, else of_real
  Param& require();
  Param& or_prior(std::vector<std::string> hyperpriors);  ///< also accepts `name ~ hyperprior(...)`
  Param& or_schedule();                  ///< also accepts a schedule (a scale)
  Param& defaults_to_declaration();
  /// An integer whose value 0 stands for min(cap, |S|) of the environment, resolved when the run
  /// knows the environment (the paper's EM baseline: min(25, |S|) states).
  Param& sized_by_environment(int cap);

  bool in_range(double v) const;
  /// "[1, 10000000]", "> 0", "[0, 1]", "" for an unbounded parameter.
  std::string range_text() const;
  /// The type as a user reads it: "whole number in [1, 10000000]", "number > 0, or a gamma or
  /// fixed prior", "one of cell, action, random", "planner", "string (file)".
  std::string type_text() const;
};

/// A problem found by an entry's own cross-parameter check: the parameter it is about ("" for
/// the call as a whole) and a sentence.
struct Problem {
  std::string param;
  std::string message;
};

// ---- kernels ----------------------------------------------------------------------------------
// A prior's posterior sampler implements ppi::PriorKernel (inference/prior_chain.hpp): it starts
// chains that the runtime advances one sweep at a time. Every other program step is a ppi::Kernel
// (engine/kernel.hpp). A kernel entry provides one of the two factories.

class Kernel;
struct KernelContext;

// ---- inference-program templates (approach entries) ------------------------------------------

/// Where a program step's kernel comes from: the kernel a factor's entry names for a role
/// (`kernels` of the world prior, policy prior or coupling entry), or a kernel named directly.
enum class KernelSource { world_prior, policy_prior, coupling, named };

/// How often a phase of a program runs.
enum class PhaseRepeat {
  pool,        ///< before the sweeps: a pool of samples (burn-in, then `pool` draws every `thin`)
  sweeps,      ///< every sweep k = 1 .. burnin + samples·thin
  per_sample,  ///< once for every recorded sample
  fit,         ///< an optimisation: `restarts` × up to `iterations`
};

/// What a program step draws or weighs.
enum class StepTarget {
  world,    ///< M, the world model
  policy,   ///< π_e, the expert's policy
  weights,  ///< w(M), the recorded samples' weights
};

/// What a program step conditions on.
enum class StepInput {
  agent_data,           ///< D_a, the agent's own histories
  expert_observations,  ///< D_e^{o,r}, the observations and rewards of the expert's
  expert_actions,       ///< D_e^a, the expert's actions
  plans,                ///< plan(M), every recorded model solved by the plan chain
  policy_samples,       ///< π_1..π_J, the recorded policy samples
  coupling,             ///< f_M(π_e), spelt out with its schedule when tempered
};

/// The paper's notation of each, as listings print it: "M", "π_e", "w(M)"; "D_a", "D_e^{o,r}",
/// "D_e^a", "plan(M)", "π_1..π_J", "f_M(π_e)".
std::string_view notation(StepTarget target);
std::string_view notation(StepInput input);

struct StepTemplate {
  KernelSource source = KernelSource::named;
  std::string role;               ///< the role (sources other than `named`) or the kernel name
  StepTarget updates = StepTarget::world;
  std::vector<StepInput> given;   ///< data absent from the graph are dropped, f_M absent without a coupling
};

struct PhaseTemplate {
  std::string name;
  PhaseRepeat repeat = PhaseRepeat::sweeps;
  std::vector<StepTemplate> steps;
};

enum class PolicyUse {
  none,     ///< the approach ignores any policy prior (a warning if one is declared)
  uniform,  ///< it assumes the uniform policy prior (approach #1)
  sampled,  ///< it samples policies from a policy prior
};

/// What an approach entry needs from the spec and the program it runs.
struct ApproachRules {
  std::string paper;                ///< "approach #3 (joint model-policy inference)"
  PolicyUse policy = PolicyUse::none;
  std::string default_policy;       ///< policy-prior entry used when the spec declares none
  std::string default_world;        ///< world-prior entry used when the spec declares none (empty: ipomdp)
  /// The coupling used when the spec declares none (empty function: none), from the checked
  /// settings of the approach (e.g. a schedule over its burn-in).
  std::function<std::optional<ResolvedCall>(const Registry& registry, const ResolvedCall& approach)> default_coupling;
  std::vector<PhaseTemplate> phases;
  /// Roles the priors and coupling must provide beyond those the steps name.
  std::vector<std::pair<KernelSource, std::string>> requires_roles;
  std::string records;              ///< what a run keeps: "M every thin sweeps after the burn-in"
};

// ---- entries ----------------------------------------------------------------------------------
// An entry is what every kind shares (name, doc, signature, cross-parameter checks) and the part
// of its kind: the behaviour its factory returns and the facts the checker reads. Registry::add
// refuses an entry whose part is of another kind or lacks what its kind runs.

/// Environments: a tabular problem and when its episodes end, or a world known only as a
/// simulator (one of the two).
struct EnvironmentPart {
  /// Builds the tabular problem (`path` values hold the resolved file).
  std::function<Pomdp(const ResolvedCall&)> make;
  /// When an episode ends before the step cap under a rule, for the problem `make` built (empty:
  /// the problem's largest reward, unless the rule is cap).
  std::function<EpisodeEnd(const ResolvedCall&, const Pomdp&, EpisodeEndRule)> episode_end;
  /// Builds the world as a simulator (instead of `make`), its episodes ended as the experiment's
  /// `episode_end` rule says (runtime/world_simulator.hpp; docs/simulators.md). Built once per
  /// run; its trials share it.
  std::function<std::shared_ptr<const WorldSimulator>(const ResolvedCall&, EpisodeEndRule)> simulator;
};

/// Experts: the demonstrator.
struct ExpertPart {
  /// Gives no demonstrations (D_e is empty: `none`); such an expert needs no `make`.
  bool no_demonstrations = false;
  /// Plans in the world's tabular model (`optimal`): refused where it is written for a world
  /// known only as a simulator.
  bool plans_in_model = false;
  /// The demonstrator of a checked call in the world `world` (which outlives it; world.model() is
  /// its tabular model, when it has one), its planner seeded with `seed`; `registry` builds the
  /// entries the call names (an inner expert, a planner).
  std::function<Expert(const ResolvedCall&, const Registry& registry, const WorldSimulator& world, std::uint64_t seed)> make;
};

/// World-model priors, policy priors and couplings (the factors of the graph): the kernels they
/// provide for the roles the approaches' programs name.
struct FactorPart {
  /// role → kernel entry name ("posterior" → "sample_world"): the roles provided, each with its
  /// kernel (the default one where a parameter picks it).
  std::map<std::string, std::string> kernels;
  /// A role whose kernel a word parameter of the call picks: ipomdp's `sampler` picks the
  /// `posterior` kernel (weak_limit → sample_world, beam → beam_world).
  struct KernelPick {
    std::string param;                          ///< a word parameter of the entry
    std::map<std::string, std::string> by_word;  ///< each of its choices → kernel entry name
  };
  std::map<std::string, KernelPick> kernel_picks;  ///< role → the pick (every role in `kernels`)
  /// Policy priors: every policy equally likely (approach #1's assumption).
  bool uniform = false;
};

/// Schedules: a_k at sweep k = 1, 2, ...
struct SchedulePart {
  std::function<double(const ResolvedCall&, long long sweep)> value;
};

/// Planners: the planner of a checked call, its options bound.
struct PlannerPart {
  std::function<std::shared_ptr<const Planner>(const ResolvedCall&)> make;
};

/// Action rules: the rule of a checked call.
struct ActionRulePart {
  std::function<std::shared_ptr<const ActionRule>(const ResolvedCall&)> make;
};

/// Approaches: what they need from the spec and the program they run.
struct ApproachPart {
  ApproachRules rules;
};

/// Kernels: what the step draws and from what (for the reference), and one of the two factories.
struct KernelPart {
  std::string updates;
  std::string given;
  /// Posterior kernels of priors: the sampler from the prior's checked call.
  std::function<std::unique_ptr<PriorKernel>(const ResolvedCall& prior)> make_prior;
  /// Every other step (weights, Gibbs and MH steps, fits): built for one program step.
  std::function<std::unique_ptr<Kernel>(const KernelContext& context)> make;
};

/// One registry entry: the members every kind has, and the part of its kind (none for
/// hyperpriors and the experiment's settings).
struct Entry {
  EntryKind kind = EntryKind::environment;
  std::string name;
  std::string doc;      ///< one line
  std::string details;  ///< optional: where it comes from, what it computes (one paragraph)
  std::string example;  ///< a .ppl example using it
  std::vector<Param> params;
  std::string origin = "built-in";  ///< "built-in", or the plugin that registered it

  /// Cross-parameter checks on a complete call (ranges of single parameters are checked from the
  /// signature before this runs).
  std::function<std::vector<Problem>(const ResolvedCall&)> validate;

  using Part = std::variant<std::monostate, EnvironmentPart, ExpertPart, FactorPart, SchedulePart, PlannerPart,
                            ActionRulePart, ApproachPart, KernelPart>;
  Part part;

  /// The part of a kind, to fill in (made when the entry has none yet; std::logic_error when it
  /// holds another kind's) or to read (an entry of another kind reads as an empty part).
  EnvironmentPart& environment() { return fill<EnvironmentPart>(); }
  const EnvironmentPart& environment() const { return read<EnvironmentPart>(); }
  ExpertPart& expert() { return fill<ExpertPart>(); }
  const ExpertPart& expert() const { return read<ExpertPart>(); }
  FactorPart& factor() { return fill<FactorPart>(); }
  const FactorPart& factor() const { return read<FactorPart>(); }
  SchedulePart& schedule() { return fill<SchedulePart>(); }
  const SchedulePart& schedule() const { return read<SchedulePart>(); }
  PlannerPart& planner() { return fill<PlannerPart>(); }
  const PlannerPart& planner() const { return read<PlannerPart>(); }
  ActionRulePart& action_rule() { return fill<ActionRulePart>(); }
  const ActionRulePart& action_rule() const { return read<ActionRulePart>(); }
  ApproachRules& approach() { return fill<ApproachPart>().rules; }
  const ApproachRules& approach() const { return read<ApproachPart>().rules; }
  KernelPart& kernel() { return fill<KernelPart>(); }
  const KernelPart& kernel() const { return read<KernelPart>(); }

  const Param* param(std::string_view name) const;
  /// Whether the entry is a factor (prior, coupling) that provides a kernel for `role`.
  bool provides(std::string_view role) const;
  /// The kernel entry name `call` (a call of this entry) runs for `role`: the parameter's pick or
  /// `factor().kernels[role]`; "" when the entry provides no such role.
  std::string kernel_for(std::string_view role, const ResolvedCall& call) const;
  /// `pbvi(beliefs = 500, backups = 25, tolerance = 0)`: the call with every default.
  std::string signature() const;

 private:
  template <class P>
  P& fill() {
    if (std::holds_alternative<std::monostate>(part)) part = P{};
    if (P* p = std::get_if<P>(&part)) return *p;
    throw std::logic_error("registry entry '" + name + "' already holds the part of another kind");
  }
  template <class P>
  const P& read() const {
    if (const P* p = std::get_if<P>(&part)) return *p;
    static const P none{};  // an entry of another kind reads as having nothing of this one
    return none;
  }
};

class Registry {
 public:
  Registry() = default;

  /// Adds an entry; std::invalid_argument when (kind, name) is taken, a name is not a .ppl name,
  /// a parameter is repeated, a default does not fit its parameter's type and range, the entry
  /// carries another kind's part, or its part lacks what its kind runs (the factory of an
  /// environment, expert, planner, action rule or kernel; a schedule's value).
  const Entry& add(Entry entry);

  // The same, with the kind set: what built-ins and user code call.
  const Entry& register_environment(Entry e);
  const Entry& register_expert(Entry e);
  const Entry& register_world_prior(Entry e);
  const Entry& register_policy_prior(Entry e);
  const Entry& register_hyperprior(Entry e);
  const Entry& register_coupling(Entry e);
  const Entry& register_schedule(Entry e);
  const Entry& register_planner(Entry e);
  const Entry& register_action_rule(Entry e);
  const Entry& register_approach(Entry e);
  const Entry& register_settings(Entry e);
  const Entry& register_kernel(Entry e);

  /// The entry (kind, name), or nullptr.
  const Entry* find(EntryKind kind, std::string_view name) const;
  /// The entry (kind, name); ppi::UsageError "planner 'x' is not registered" when there is none.
  const Entry& require(EntryKind kind, std::string_view name) const;
  /// Every entry named `name`, whatever its kind (for "X is a planner, not a world-model prior").
  std::vector<const Entry*> find_any(std::string_view name) const;
  /// The entries of one kind, in registration order.
  std::vector<const Entry*> entries(EntryKind kind) const;
  std::vector<std::string_view> names(EntryKind kind) const;
  /// Every entry, in registration order.
  std::vector<const Entry*> all() const;
  std::size_t size() const { return entries_.size(); }

  /// The origin recorded on entries added from now on ("built-in" by default); load_plugin sets
  /// it to the plugin's path while the plugin registers.
  void set_origin(std::string origin) { origin_ = std::move(origin); }
  const std::string& origin() const { return origin_; }

 private:
  std::vector<std::unique_ptr<Entry>> entries_;
  std::map<std::pair<EntryKind, std::string>, const Entry*, std::less<>> index_;
  std::string origin_ = "built-in";
};

/// Adds every built-in entry (engine/registry_builtins.cpp).
void register_builtins(Registry& registry);

/// The built-ins only: constructed on first use, never modified afterwards.
const Registry& default_registry();

/// A new registry holding the built-ins (to add user entries or plugins to).
Registry make_registry();

/// Completes a call whose arguments may be partial (defaults of registered entries): fills every
/// missing argument from the entry's signature, recursively. std::invalid_argument for an unknown
/// entry or argument, or a required argument that is missing.
ResolvedCall complete_call(const Registry& registry, EntryKind kind, std::string entry,
                           std::vector<std::pair<std::string, Value>> args = {});

/// The call `name(args...)` of an entry of `kind`, as written (a default value of a parameter that
/// names an entry; complete_call fills in the rest).
ResolvedCall call_of(EntryKind kind, std::string name, std::vector<Argument> args = {});

/// The registry kind of the entry a program step's kernel comes from (world_prior, policy_prior
/// or coupling; `named` steps have none: std::logic_error).
EntryKind owner_kind(KernelSource source);

/// A program step's kernel resolved through the factor that provides it.
struct RoleKernel {
  const Entry* owner = nullptr;   ///< the prior's or coupling's entry (nullptr: not registered)
  std::string name;               ///< the kernel entry it names for the role ("" when it lacks the role)
  const Entry* kernel = nullptr;  ///< that kernel entry (nullptr when not registered)
};
/// The kernel `owner_call` (a prior or coupling call) provides for `role`: what the checker, the
/// program builder and the kernels' context all resolve through.
RoleKernel resolve_role(const Registry& registry, const ResolvedCall& owner_call, std::string_view role);

/// a_k of a scale value at sweep k: a number, a schedule call, or a reference resolved by `lookup`.
double scale_at(const Registry& registry, const Value& scale, long long sweep,
                const std::function<const Value*(std::string_view)>& lookup = {});

// ---- the reference (ppi kernels, docs/language.md) ---------------------------------------------

/// Plain-text listing of every entry, grouped by kind, each with its signature, doc and parameters.
/// When `only` is non-empty, just the entries with those names.
std::string registry_text(const Registry& registry, const std::vector<std::string>& only = {});
/// The markdown reference pasted between the GENERATED markers of docs/language.md.
std::string registry_markdown(const Registry& registry);
/// JSON array of entries: kind, name, doc, origin, params (name, type, range, default, required, doc), example.
nlohmann::json registry_json(const Registry& registry, const std::vector<std::string>& only = {});

}  // namespace ppi
