#pragma once
// The syntax tree of a .ppl spec, exactly as written (names are not resolved, values not
// checked: that is lang/check's job). Every node carries the Span of the text it came from.
//
//   Spec        = the statements of one file, in order
//   Statement   = EnvironmentDecl | ExpertDecl | WorldDecl | PolicyDecl | CoupleDecl
//               | ScheduleDecl | InferDecl | PlanDecl | ExperimentDecl | SweepDecl | IncludeDecl
//   Expr        = Number | String | Call | Negate | Binary
//   Call        = callee [ "(" Arg, ... ")" ]   a bare name is a Call without parentheses
//   Arg         = positional expr | name "=" expr | name "~" call (a prior on a parameter)
//   Block       = "{" Arg ... "}"              settings are Args that always have a name
//
// A bare identifier in an expression (`a`, `n`, `N`, `uniform`) is a Call with has_parens ==
// false and no arguments: whether it names a declaration, a protocol variable or a registry
// entry taking no arguments is decided by name resolution, not by the grammar.
// This header does not include Spirit; only lang/parser.cpp does.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "lang/source.hpp"

namespace ppi::lang::ast {

/// A heap-allocated value with value semantics (deep copy), for the recursive nodes.
template <class T>
class Box {
 public:
  Box() = default;
  Box(T value) : p_(std::make_unique<T>(std::move(value))) {}  // NOLINT: implicit by design
  Box(const Box& o) : p_(o.p_ ? std::make_unique<T>(*o.p_) : nullptr) {}
  Box(Box&&) noexcept = default;
  Box& operator=(const Box& o) {
    if (this != &o) p_ = o.p_ ? std::make_unique<T>(*o.p_) : nullptr;
    return *this;
  }
  Box& operator=(Box&&) noexcept = default;
  ~Box() = default;

  explicit operator bool() const { return p_ != nullptr; }
  T& operator*() { return *p_; }
  const T& operator*() const { return *p_; }
  T* operator->() { return p_.get(); }
  const T* operator->() const { return p_.get(); }

 private:
  std::unique_ptr<T> p_;
};

struct Ident {
  Span span;
  std::string name;
};

/// A number as written: `4`, `0.5`, `.5`, `5.`, `1e3`, `2.5E-4` (a leading minus is a Negate).
struct Number {
  Span span;
  double value = 0;
  std::string text;  // the source spelling, kept for printing and for is_integer()
  /// True when written without a decimal point or exponent (`4`, not `4.0` or `4e0`).
  bool is_integer() const { return text.find_first_of(".eE") == std::string::npos; }
};

/// A double-quoted string; `value` has its escapes (\" \\ \n \t \r) decoded.
struct String {
  Span span;
  std::string value;
};

struct Arg;
struct Expr;

/// `name`, `name()` or `name(args)`.
struct Call {
  Span span;
  Ident callee;
  bool has_parens = false;
  std::vector<Arg> args;

  /// The named argument (or setting) `key`, or nullptr.
  const Arg* find(std::string_view key) const;
  /// Number of positional arguments (they come before any named one).
  std::size_t positional_count() const;
};

/// `-operand`.
struct Negate {
  Span span;  // from the minus sign to the end of the operand
  Box<Expr> operand;
};

enum class BinaryOp : char { add = '+', sub = '-', mul = '*', div = '/', pow = '^' };

/// `lhs op rhs`; + - * / are left-associative, ^ is right-associative and binds tighter than
/// unary minus on its left (`-2^2` is `-(2^2)`).
struct Binary {
  Span span;
  BinaryOp op = BinaryOp::add;
  Box<Expr> lhs;
  Box<Expr> rhs;
};

struct Expr {
  std::variant<Number, String, Call, Negate, Binary> node;

  Span span() const;
  template <class T>
  const T* as() const { return std::get_if<T>(&node); }
  template <class T>
  T* as() { return std::get_if<T>(&node); }
};

enum class ArgKind {
  positional,  // `expr`
  value,       // `name = expr`
  prior,       // `name ~ call`; value then holds a Call
};

struct Arg {
  Span span;
  ArgKind kind = ArgKind::positional;
  Ident name;  // empty (invalid span) for a positional argument
  Expr value;
};

/// `{ key = expr; key ~ call; ... }`; every setting is an Arg of kind value or prior.
struct Block {
  Span span;
  std::vector<Arg> settings;

  const Arg* find(std::string_view key) const;
};

/// `environment NAME = expr;` — a built-in problem (`tiger`, `rocksample(n = 4, k = 4)`) or a
/// Cassandra file (`pomdp("tiger.95.POMDP")`).
struct EnvironmentDecl {
  Span span;
  Ident name;
  Expr value;
};

/// `expert NAME = expr;` — how demonstrations are produced.
struct ExpertDecl {
  Span span;
  Ident name;
  Expr value;
};

/// `world NAME ~ call;` — the world-model prior g_M.
struct WorldDecl {
  Span span;
  Ident name;
  Call prior;
};

/// `policy NAME ~ call;` — the policy prior g_pi.
struct PolicyDecl {
  Span span;
  Ident name;
  Call prior;
};

/// `couple NAME(POLICY | WORLD) = expr;` — the coupling f_M(pi).
struct CoupleDecl {
  Span span;
  Ident name;
  Ident policy;
  Ident world;
  Expr value;
};

/// `schedule NAME = expr;` — a temperature schedule (or any named value).
struct ScheduleDecl {
  Span span;
  Ident name;
  Expr value;
};

/// `infer APPROACH;` or `infer APPROACH { settings }`.
struct InferDecl {
  Span span;
  Ident approach;
  std::optional<Block> block;
};

/// `plan call, call, ...;` — the planners used on sampled models.
struct PlanDecl {
  Span span;
  std::vector<Call> planners;
};

/// `experiment { settings }` — the protocol.
struct ExperimentDecl {
  Span span;
  Block block;
};

/// One axis of a sweep: `KEY = value, value, ...;` where KEY is a statement (`environment`,
/// `expert`, `world`, `policy`, `infer`, `plan`) whose value each cell replaces, or a setting
/// `BLOCK.NAME` as `--set` takes it (`experiment.trials`, `infer.burnin`, `pbvi.beliefs`).
struct SweepAxis {
  Span span;
  Ident key;                  ///< the statement keyword or the BLOCK of BLOCK.NAME
  std::optional<Ident> name;  ///< NAME of BLOCK.NAME
  std::vector<Expr> values;   ///< at least one
  /// "environment" or "pbvi.beliefs".
  std::string text() const { return name ? key.name + "." + name->name : key.name; }
};

/// `sweep { axis ... }` — a grid of experiments: the cells are every combination of the axes'
/// values (the first axis varies slowest), each the rest of the spec with those values put in.
struct SweepDecl {
  Span span;
  std::vector<SweepAxis> axes;
};

struct Statement;

/// `include "path";` — `file` is the included file (kNoFile when it could not be read or closes
/// a cycle) and `statements` are its statements, parsed in place.
struct IncludeDecl {
  Span span;
  String path;
  FileId file = kNoFile;
  std::vector<Statement> statements;
};

struct Statement {
  std::variant<EnvironmentDecl, ExpertDecl, WorldDecl, PolicyDecl, CoupleDecl, ScheduleDecl, InferDecl, PlanDecl,
               ExperimentDecl, SweepDecl, IncludeDecl>
      node;

  Span span() const;
  /// The statement's keyword: "environment", "expert", ..., "include".
  std::string_view keyword() const;
  template <class T>
  const T* as() const { return std::get_if<T>(&node); }
  template <class T>
  T* as() { return std::get_if<T>(&node); }
};

/// One parsed file (the root spec; included files hang off their IncludeDecl).
struct Spec {
  FileId file = kNoFile;
  std::vector<Statement> statements;
};

/// The statements of `spec` with every include replaced by the statements of the included file
/// (recursively), in source order; IncludeDecl nodes themselves are left out.
std::vector<const Statement*> flatten(const Spec& spec);

/// Helper for std::visit: `std::visit(overloaded{[](const Number&) {...}, ...}, e.node)`.
template <class... F>
struct overloaded : F... {
  using F::operator()...;
};
template <class... F>
overloaded(F...) -> overloaded<F...>;

/// Statement keywords, in the order of Statement's alternatives.
inline constexpr std::string_view kStatementKeywords[] = {"environment", "expert", "world",      "policy",
                                                           "couple",      "schedule", "infer",    "plan",
                                                           "experiment",  "sweep",    "include"};

}  // namespace ppi::lang::ast
