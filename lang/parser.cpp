// The .ppl grammar in Boost.Spirit X3, and the driver around it. This is the only translation unit
// that includes Spirit (compile time and memory), so the rules are declared, defined and
// instantiated here once, for the one context type of the driver.
//
// Layout, after the X3 examples rexpr_full and calc9:
//   1. lexical helpers in plain C++ (trivia, tokens), shared by the grammar and error recovery;
//   2. the parse state reached from the X3 context (file, base pointer, diagnostics, brackets);
//   3. primitive parsers (skipper, names, keywords, numbers, strings, punctuation) and two
//      directives: named(...) gives an expectation its plain-words description, nest[...]
//      bounds recursion;
//   4. rule IDs (on_success writes the node's Span, the setting rule recovers from errors),
//      rule declarations and definitions;
//   5. the driver: one statement at a time, error messages, resynchronisation, includes.
// X3's own error reporter is not used: expectation failures carry a description string (a key
// starting with '@' or '<' selects special wording or placement) and the driver renders them.
#include "lang/parser.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>
#include <system_error>

#include <boost/fusion/include/adapt_struct.hpp>
#include <boost/fusion/include/at_c.hpp>
#include <boost/spirit/home/x3.hpp>
#include <fmt/format.h>

BOOST_FUSION_ADAPT_STRUCT(ppi::lang::ast::EnvironmentDecl, name, value)
BOOST_FUSION_ADAPT_STRUCT(ppi::lang::ast::ExpertDecl, name, value)
BOOST_FUSION_ADAPT_STRUCT(ppi::lang::ast::WorldDecl, name, prior)
BOOST_FUSION_ADAPT_STRUCT(ppi::lang::ast::PolicyDecl, name, prior)
BOOST_FUSION_ADAPT_STRUCT(ppi::lang::ast::CoupleDecl, name, policy, world, value)
BOOST_FUSION_ADAPT_STRUCT(ppi::lang::ast::ScheduleDecl, name, value)

namespace ppi::lang {
namespace {

namespace x3 = boost::spirit::x3;
namespace fusion = boost::fusion;
using It = const char*;
using Failure = x3::expectation_failure<It>;

// ---------------------------------------------------------------------------------------------
// 1. Lexical helpers

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_alpha(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
bool is_ident_start(char c) { return is_alpha(c) || c == '_'; }
bool is_ident_char(char c) { return is_ident_start(c) || is_digit(c); }
bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

/// Skips whitespace and comments. An unterminated `/*` sets *unterminated to its start and
/// returns `end`.
It skip_trivia(It p, It end, It* unterminated = nullptr) {
  while (p != end) {
    if (is_space(*p)) {
      ++p;
    } else if (*p == '#' || (*p == '/' && p + 1 != end && p[1] == '/')) {
      while (p != end && *p != '\n') ++p;
    } else if (*p == '/' && p + 1 != end && p[1] == '*') {
      const It start = p;
      p += 2;
      while (p != end && !(*p == '*' && p + 1 != end && p[1] == '/')) ++p;
      if (p == end) {
        if (unterminated) *unterminated = start;
        return end;
      }
      p += 2;
    } else {
      break;
    }
  }
  return p;
}

/// End of the token starting at `p` (not trivia): a string (to its closing quote, or the end of
/// the line when unterminated), a run of name/number characters, or a single character.
It token_end(It p, It end) {
  if (p == end) return p;
  if (*p == '"') {
    ++p;
    while (p != end && *p != '"' && *p != '\n') p += (*p == '\\' && p + 1 != end && p[1] != '\n') ? 2 : 1;
    return p != end && *p == '"' ? p + 1 : p;
  }
  if (is_ident_char(*p) || (*p == '.' && p + 1 != end && is_digit(p[1]))) {
    const bool number = !is_ident_start(*p);
    while (p != end) {
      if (is_ident_char(*p) || *p == '.') {
        ++p;
      } else if (number && (*p == '+' || *p == '-') && (p[-1] == 'e' || p[-1] == 'E') && p + 1 != end &&
                 is_digit(p[1])) {
        ++p;
      } else {
        break;
      }
    }
    return p;
  }
  return p + 1;
}

bool is_statement_keyword(std::string_view w) {
  return std::find(std::begin(ast::kStatementKeywords), std::end(ast::kStatementKeywords), w) !=
         std::end(ast::kStatementKeywords);
}

/// True when `p` (a token start) begins a statement: a statement keyword that is the first token
/// on its line and is followed by what follows a keyword (a name, `{` or a string). This is how
/// a statement with a missing `;`, `)` or `}` ends before the next one instead of swallowing it;
/// the price is that a line cannot start with, say, `plan x` inside an expression.
bool is_statement_start(It p, It base, It end) {
  if (p == end || !is_ident_start(*p)) return false;
  It e = p;
  while (e != end && is_ident_char(*e)) ++e;
  if (!is_statement_keyword(std::string_view(p, static_cast<std::size_t>(e - p)))) return false;
  for (It q = p; q != base;) {
    --q;
    if (*q == '\n') break;
    if (*q != ' ' && *q != '\t' && *q != '\r') return false;
  }
  const It n = skip_trivia(e, end);
  return n != end && (is_ident_start(*n) || *n == '{' || *n == '"');
}

struct Token {
  It begin = nullptr;
  It end = nullptr;
  bool valid() const { return begin != nullptr; }
};

/// The last token that ends at or before `to`, scanning from `from`.
Token last_token_before(It from, It to, It end) {
  Token t;
  It p = from;
  for (;;) {
    p = skip_trivia(p, end);
    if (p >= to || p == end) break;
    It e = std::min(token_end(p, end), to);
    t = {p, e};
    p = e;
  }
  return t;
}

/// A token quoted for a message: printable ASCII as is (cut at 24 bytes), anything else as hex.
std::string quote_token(std::string_view s) {
  if (s.empty()) return "end of file";
  const unsigned char c0 = static_cast<unsigned char>(s[0]);
  if (c0 < 0x20 || c0 >= 0x7f) return fmt::format("byte 0x{:02x}", c0);
  std::string out;
  for (char c : s.substr(0, 24)) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) break;
    out += c;
  }
  if (s.size() > 24 && out.size() == 24) out += "...";
  return "'" + out + "'";
}

// ---------------------------------------------------------------------------------------------
// 2. Parse state

/// What every file of one parse shares.
struct Shared {
  SourceManager& sources;
  std::vector<Diagnostic>& diagnostics;
  ParseOptions options;
  std::vector<FileId> include_stack;
  bool stop = false;  // too many errors: stop everywhere
};

/// The state of one file, reached from the X3 context through state_tag.
struct State {
  Shared& shared;
  FileId file;
  It base;
  It end;
  std::vector<It> open;  // unclosed '(' and '{', innermost last, for "to match this" notes
  int depth = 0;         // nest[] recursion depth
  int operators = 0;     // binary operators in the current statement

  Span span(It b, It e) const {
    return {file, static_cast<std::uint32_t>(b - base), static_cast<std::uint32_t>(e - base)};
  }
  Span at(It p) const { return span(p, p); }
  void start_statement() {
    open.clear();
    depth = 0;
    operators = 0;
  }
};

struct state_tag;

template <class Context>
State& state_of(const Context& ctx) {
  return x3::get<state_tag>(ctx);
}

/// Records a diagnostic (with the include chain as notes); past the error limit, stops the parse.
void add_diagnostic(State& st, Diagnostic d) {
  Shared& sh = st.shared;
  if (sh.stop) return;
  for (Note& n : include_notes(sh.sources, d.span.file)) d.notes.push_back(std::move(n));
  sh.diagnostics.push_back(std::move(d));
  if (error_count(sh.diagnostics) >= sh.options.max_errors) {
    sh.diagnostics.back().notes.push_back(
        {Span{}, fmt::format("too many errors ({}); stopping here", sh.options.max_errors)});
    sh.stop = true;
  }
}

void add_error(State& st, Span span, std::string message, std::vector<Note> notes = {}) {
  add_diagnostic(st, Diagnostic{Severity::error, span, std::move(message), std::move(notes)});
}

// ---------------------------------------------------------------------------------------------
// 3. Primitive parsers and directives

/// Whitespace and comments; an unterminated block comment is an error.
struct skipper_parser : x3::parser<skipper_parser> {
  using attribute_type = x3::unused_type;

  template <class Context, class RContext, class Attribute>
  bool parse(It& first, const It& last, const Context&, RContext&, Attribute&) const {
    It unterminated = nullptr;
    const It p = skip_trivia(first, last, &unterminated);
    if (unterminated) throw Failure(unterminated, "@unterminated-comment");
    if (p == first) return false;
    first = p;
    return true;
  }
};

struct ident_parser : x3::parser<ident_parser> {
  using attribute_type = ast::Ident;

  template <class Context, class RContext, class Attribute>
  bool parse(It& first, const It& last, const Context& ctx, RContext&, Attribute& attr) const {
    It b = first;  // primitives move `first` only on success, so optional parts end spans exactly
    x3::skip_over(b, last, ctx);
    if (b == last || !is_ident_start(*b)) return false;
    It p = b;
    while (p != last && is_ident_char(*p)) ++p;
    ast::Ident id{state_of(ctx).span(b, p), std::string(b, p)};
    x3::traits::move_to(std::move(id), attr);
    first = p;
    return true;
  }
};

/// A statement keyword, not followed by a name character.
struct keyword_parser : x3::parser<keyword_parser> {
  using attribute_type = x3::unused_type;
  std::string_view word;
  constexpr explicit keyword_parser(std::string_view w) : word(w) {}

  template <class Context, class RContext, class Attribute>
  bool parse(It& first, const It& last, const Context& ctx, RContext&, Attribute&) const {
    It b = first;
    x3::skip_over(b, last, ctx);
    if (static_cast<std::size_t>(last - b) < word.size()) return false;
    if (std::string_view(b, word.size()) != word) return false;
    const It p = b + word.size();
    if (p != last && is_ident_char(*p)) return false;
    first = p;
    return true;
  }
};

/// `4`, `4.`, `4.5`, `.5`, `1e3`, `2.5E-4`. A malformed number (`1e`, `10k`, `1.2.3`) or one out
/// of the range of a double is an error, not a shorter match.
struct number_parser : x3::parser<number_parser> {
  using attribute_type = ast::Number;

  template <class Context, class RContext, class Attribute>
  bool parse(It& first, const It& last, const Context& ctx, RContext&, Attribute& attr) const {
    It p = first;
    x3::skip_over(p, last, ctx);
    It q = p;
    bool digits = false;
    while (q != last && is_digit(*q)) ++q, digits = true;
    if (q != last && *q == '.' && (digits || (q + 1 != last && is_digit(q[1])))) {
      ++q;
      while (q != last && is_digit(*q)) ++q, digits = true;
    }
    if (!digits) return false;
    if (q != last && (*q == 'e' || *q == 'E')) {
      It r = q + 1;
      if (r != last && (*r == '+' || *r == '-')) ++r;
      if (r == last || !is_digit(*r)) throw Failure(p, "@bad-number");
      while (r != last && is_digit(*r)) ++r;
      q = r;
    }
    if (q != last && (is_ident_char(*q) || *q == '.')) throw Failure(p, "@bad-number");
    double value = 0;
    const auto [ptr, ec] = std::from_chars(p, q, value);
    if (ec == std::errc::result_out_of_range) throw Failure(p, "@number-range");
    if (ec != std::errc() || ptr != q) throw Failure(p, "@bad-number");
    ast::Number n{state_of(ctx).span(p, q), value, std::string(p, q)};
    x3::traits::move_to(std::move(n), attr);
    first = q;
    return true;
  }
};

/// A double-quoted string on one line, with the escapes \" \\ \n \t \r.
struct string_parser : x3::parser<string_parser> {
  using attribute_type = ast::String;

  template <class Context, class RContext, class Attribute>
  bool parse(It& first, const It& last, const Context& ctx, RContext&, Attribute& attr) const {
    It b = first;
    x3::skip_over(b, last, ctx);
    if (b == last || *b != '"') return false;
    It q = b + 1;
    std::string value;
    for (;;) {
      if (q == last || *q == '\n') throw Failure(b, "@unterminated-string");
      const char c = *q;
      if (c == '"') {
        ++q;
        break;
      }
      if (c == '\\') {
        if (q + 1 == last || q[1] == '\n') throw Failure(b, "@unterminated-string");
        switch (q[1]) {
          case 'n': value += '\n'; break;
          case 't': value += '\t'; break;
          case 'r': value += '\r'; break;
          case '"': value += '"'; break;
          case '\\': value += '\\'; break;
          default: throw Failure(q, "@bad-escape");
        }
        q += 2;
        continue;
      }
      value += c;
      ++q;
    }
    ast::String s{state_of(ctx).span(b, q), std::move(value)};
    x3::traits::move_to(std::move(s), attr);
    first = q;
    return true;
  }
};

/// One punctuation character. Opening brackets are remembered (for "to match this '('" notes)
/// and closing ones forget them; `offset` variants yield their offset as the attribute.
enum class Bracket { none, open, close };

template <bool WithOffset>
struct punct_parser : x3::parser<punct_parser<WithOffset>> {
  using attribute_type = std::conditional_t<WithOffset, std::uint32_t, x3::unused_type>;
  char ch;
  Bracket bracket;
  constexpr punct_parser(char c, Bracket b) : ch(c), bracket(b) {}

  template <class Context, class RContext, class Attribute>
  bool parse(It& first, const It& last, const Context& ctx, RContext&, Attribute& attr) const {
    It b = first;
    x3::skip_over(b, last, ctx);
    if (b == last || *b != ch) return false;
    State& st = state_of(ctx);
    if (bracket == Bracket::open) st.open.push_back(b);
    if (bracket == Bracket::close && !st.open.empty()) st.open.pop_back();
    if constexpr (WithOffset) x3::traits::move_to(static_cast<std::uint32_t>(b - st.base), attr);
    first = b + 1;
    return true;
  }
};

/// Fails, consuming nothing, at a statement start (see is_statement_start), so that a block or
/// an argument list missing its closing bracket ends before the next statement.
struct no_statement_ahead_parser : x3::parser<no_statement_ahead_parser> {
  using attribute_type = x3::unused_type;

  template <class Context, class RContext, class Attribute>
  bool parse(It& first, const It& last, const Context& ctx, RContext&, Attribute&) const {
    const State& st = state_of(ctx);
    return !is_statement_start(skip_trivia(first, last), st.base, last);
  }
};

/// named(what, p): p, described as `what` when an expectation of it fails.
template <class Subject>
struct named_directive : x3::unary_parser<Subject, named_directive<Subject>> {
  using base_type = x3::unary_parser<Subject, named_directive<Subject>>;
  using subject_type = Subject;
  static bool const is_pass_through_unary = true;
  static bool const handles_container = Subject::handles_container;
  const char* description;
  constexpr named_directive(const Subject& subject, const char* what) : base_type(subject), description(what) {}

  template <class Context, class RContext, class Attribute>
  bool parse(It& first, const It& last, const Context& ctx, RContext& rctx, Attribute& attr) const {
    return this->subject.parse(first, last, ctx, rctx, attr);
  }
};

template <class Subject>
constexpr auto named(const char* what, const Subject& subject) {
  using P = typename x3::extension::as_parser<Subject>::value_type;
  return named_directive<P>(x3::as_parser(subject), what);
}

/// nest[p]: p, one level deeper; past kMaxNesting levels an error instead of a stack overflow.
template <class Subject>
struct nest_directive : x3::unary_parser<Subject, nest_directive<Subject>> {
  using base_type = x3::unary_parser<Subject, nest_directive<Subject>>;
  using subject_type = Subject;
  static bool const is_pass_through_unary = true;
  static bool const handles_container = Subject::handles_container;
  constexpr explicit nest_directive(const Subject& subject) : base_type(subject) {}

  template <class Context, class RContext, class Attribute>
  bool parse(It& first, const It& last, const Context& ctx, RContext& rctx, Attribute& attr) const {
    State& st = state_of(ctx);
    if (st.depth >= kMaxNesting) throw Failure(skip_trivia(first, last), "@too-deep");
    struct Level {
      int& depth;
      explicit Level(int& d) : depth(d) { ++depth; }
      ~Level() { --depth; }
      Level(const Level&) = delete;
      Level& operator=(const Level&) = delete;
    } level(st.depth);
    return this->subject.parse(first, last, ctx, rctx, attr);
  }
};

struct nest_gen {
  template <class Subject>
  constexpr auto operator[](const Subject& subject) const {
    using P = typename x3::extension::as_parser<Subject>::value_type;
    return nest_directive<P>(x3::as_parser(subject));
  }
};

}  // namespace
}  // namespace ppi::lang

namespace boost::spirit::x3 {
template <class Subject>
struct get_info<ppi::lang::named_directive<Subject>> {
  using result_type = std::string;
  std::string operator()(const ppi::lang::named_directive<Subject>& p) const { return p.description; }
};
// named(...)[action] describes itself like named(...).
template <class Subject, class Action>
struct get_info<action<ppi::lang::named_directive<Subject>, Action>> {
  using result_type = std::string;
  std::string operator()(const action<ppi::lang::named_directive<Subject>, Action>& p) const {
    return p.subject.description;
  }
};
}  // namespace boost::spirit::x3

namespace ppi::lang {
namespace {

constexpr skipper_parser skipper{};
constexpr ident_parser ident{};
constexpr number_parser number{};
constexpr string_parser string_lit{};
constexpr no_statement_ahead_parser no_statement_ahead{};
constexpr nest_gen nest{};
constexpr punct_parser<false> open_paren{'(', Bracket::open};
constexpr punct_parser<false> close_paren{')', Bracket::close};
constexpr punct_parser<false> open_brace{'{', Bracket::open};
constexpr punct_parser<false> close_brace{'}', Bracket::close};
constexpr punct_parser<true> minus_at{'-', Bracket::none};
constexpr punct_parser<false> optional_semicolon{';', Bracket::none};

// ---------------------------------------------------------------------------------------------
// 4. Rules

// Spans: X3 hands on_success() the rule's attribute only when the rule has no semantic actions,
// so instead of annotate_on_success every rule whose node has a span wraps its definition in
// spanned[...], which writes the span into the rule's attribute (X3's "rule context") after a
// successful match: from the first token (after trivia) to the end of the match.
template <class Subject>
struct spanned_directive : x3::unary_parser<Subject, spanned_directive<Subject>> {
  using base_type = x3::unary_parser<Subject, spanned_directive<Subject>>;
  using subject_type = Subject;
  static bool const is_pass_through_unary = true;
  static bool const handles_container = Subject::handles_container;
  constexpr explicit spanned_directive(const Subject& subject) : base_type(subject) {}

  template <class Context, class RContext, class Attribute>
  bool parse(It& first, const It& last, const Context& ctx, RContext& node, Attribute& attr) const {
    const It begin = skip_trivia(first, last);
    if (!this->subject.parse(first, last, ctx, node, attr)) return false;
    static_assert(requires { node.span = Span{}; }, "spanned[] is for rules whose attribute has a span");
    node.span = state_of(ctx).span(begin, first);
    return true;
  }
};

struct spanned_gen {
  template <class Subject>
  constexpr auto operator[](const Subject& subject) const {
    using P = typename x3::extension::as_parser<Subject>::value_type;
    return spanned_directive<P>(x3::as_parser(subject));
  }
};
constexpr spanned_gen spanned{};

struct expr_class;
struct term_class;
struct unary_class;
struct power_class;
struct primary_class;
struct call_class;
struct arg_class;
struct block_class;
struct environment_class;
struct expert_class;
struct world_class;
struct policy_class;
struct couple_class;
struct schedule_class;
struct infer_class;
struct plan_class;
struct experiment_class;
struct sweep_axis_class;
struct sweep_class;
struct include_class;
struct statement_class;
struct setting_class;  // recovers from its own errors (on_error); defined after the driver helpers

x3::rule<expr_class, ast::Expr> const expr = "@expr";
x3::rule<term_class, ast::Expr> const term = "@expr";
x3::rule<unary_class, ast::Expr> const unary = "@expr";
x3::rule<power_class, ast::Expr> const power = "@expr";
x3::rule<primary_class, ast::Expr> const primary = "@expr";
x3::rule<call_class, ast::Call> const call = "a name";
x3::rule<arg_class, ast::Arg> const arg = "an argument";
x3::rule<setting_class, ast::Arg> const setting = "a setting";
x3::rule<block_class, ast::Block> const block = "'{'";
x3::rule<environment_class, ast::EnvironmentDecl> const environment = "environment";
x3::rule<expert_class, ast::ExpertDecl> const expert = "expert";
x3::rule<world_class, ast::WorldDecl> const world = "world";
x3::rule<policy_class, ast::PolicyDecl> const policy = "policy";
x3::rule<couple_class, ast::CoupleDecl> const couple = "couple";
x3::rule<schedule_class, ast::ScheduleDecl> const schedule = "schedule";
x3::rule<infer_class, ast::InferDecl> const infer = "infer";
x3::rule<plan_class, ast::PlanDecl> const plan = "plan";
x3::rule<experiment_class, ast::ExperimentDecl> const experiment = "experiment";
x3::rule<sweep_axis_class, ast::SweepAxis> const sweep_axis = "a sweep axis";
x3::rule<sweep_class, ast::SweepDecl> const sweep = "sweep";
x3::rule<include_class, ast::IncludeDecl> const include = "include";
x3::rule<statement_class, ast::Statement> const statement = "a statement";

// Semantic actions.
const auto to_val = [](auto& ctx) { x3::_val(ctx) = std::move(x3::_attr(ctx)); };
const auto to_expr = [](auto& ctx) { x3::_val(ctx) = ast::Expr{std::move(x3::_attr(ctx))}; };
const auto to_statement = [](auto& ctx) { x3::_val(ctx).node = std::move(x3::_attr(ctx)); };

template <ast::BinaryOp Op>
struct fold {
  template <class Context>
  void operator()(const Context& ctx) const {
    State& st = state_of(ctx);
    ast::Expr& v = x3::_val(ctx);
    ast::Expr& rhs = x3::_attr(ctx);
    if (++st.operators > kMaxOperators) throw Failure(st.base + rhs.span().begin, "@too-long");
    ast::Binary b;
    b.op = Op;
    b.span = join(v.span(), rhs.span());
    b.lhs = std::move(v);
    b.rhs = std::move(rhs);
    v = ast::Expr{std::move(b)};
  }
};

const auto negate = [](auto& ctx) {
  State& st = state_of(ctx);
  auto& attr = x3::_attr(ctx);
  ast::Negate n;
  ast::Expr& operand = fusion::at_c<1>(attr);
  n.span = Span{st.file, fusion::at_c<0>(attr), operand.span().end};
  n.operand = std::move(operand);
  x3::_val(ctx) = ast::Expr{std::move(n)};
};

const auto set_callee = [](auto& ctx) { x3::_val(ctx).callee = std::move(x3::_attr(ctx)); };
const auto set_parens = [](auto& ctx) { x3::_val(ctx).has_parens = true; };
const auto push_arg = [](auto& ctx) { x3::_val(ctx).args.push_back(std::move(x3::_attr(ctx))); };

template <ast::ArgKind Kind>
struct make_arg {
  template <class Context>
  void operator()(const Context& ctx) const {
    auto& attr = x3::_attr(ctx);
    ast::Arg& a = x3::_val(ctx);
    a.kind = Kind;
    if constexpr (Kind == ast::ArgKind::positional) {
      a.value = std::move(attr);
    } else {
      a.name = std::move(fusion::at_c<0>(attr));
      if constexpr (Kind == ast::ArgKind::prior)
        a.value = ast::Expr{std::move(fusion::at_c<1>(attr))};
      else
        a.value = std::move(fusion::at_c<1>(attr));
    }
  }
};

const auto set_setting_name = [](auto& ctx) { x3::_val(ctx).name = std::move(x3::_attr(ctx)); };
const auto set_setting_value = [](auto& ctx) {
  x3::_val(ctx).kind = ast::ArgKind::value;
  x3::_val(ctx).value = std::move(x3::_attr(ctx));
};
const auto set_setting_prior = [](auto& ctx) {
  x3::_val(ctx).kind = ast::ArgKind::prior;
  x3::_val(ctx).value = ast::Expr{std::move(x3::_attr(ctx))};
};
// A setting that failed and recovered has no span (on_success did not run): leave it out.
const auto push_setting = [](auto& ctx) {
  if (x3::_attr(ctx).span.valid()) x3::_val(ctx).settings.push_back(std::move(x3::_attr(ctx)));
};
const auto set_approach = [](auto& ctx) { x3::_val(ctx).approach = std::move(x3::_attr(ctx)); };
const auto set_block = [](auto& ctx) { x3::_val(ctx).block = std::move(x3::_attr(ctx)); };
const auto push_planner = [](auto& ctx) { x3::_val(ctx).planners.push_back(std::move(x3::_attr(ctx))); };
const auto set_path = [](auto& ctx) { x3::_val(ctx).path = std::move(x3::_attr(ctx)); };
const auto set_axis_key = [](auto& ctx) { x3::_val(ctx).key = std::move(x3::_attr(ctx)); };
const auto set_axis_name = [](auto& ctx) { x3::_val(ctx).name = std::move(x3::_attr(ctx)); };
const auto push_axis_value = [](auto& ctx) { x3::_val(ctx).values.push_back(std::move(x3::_attr(ctx))); };
const auto push_axis = [](auto& ctx) { x3::_val(ctx).axes.push_back(std::move(x3::_attr(ctx))); };

const char* const kExprKey = "@expr";
const auto semi_decl = named("<';' after the declaration", x3::lit(';'));

// Expressions: + - left-assoc < * / left-assoc < unary minus < ^ right-assoc < primary.
const auto expr_def = term[to_val] >> *((x3::lit('+') > named(kExprKey, term))[fold<ast::BinaryOp::add>{}] |
                                        (x3::lit('-') > named(kExprKey, term))[fold<ast::BinaryOp::sub>{}]);
const auto term_def = unary[to_val] >> *((x3::lit('*') > named(kExprKey, unary))[fold<ast::BinaryOp::mul>{}] |
                                         (x3::lit('/') > named(kExprKey, unary))[fold<ast::BinaryOp::div>{}]);
const auto unary_def = nest[(minus_at > named(kExprKey, unary))[negate] | power[to_val]];
const auto power_def = primary[to_val] >> -((x3::lit('^') > named(kExprKey, unary))[fold<ast::BinaryOp::pow>{}]);
const auto primary_def = number[to_expr] | string_lit[to_expr] | call[to_expr] |
                         (open_paren > named(kExprKey, expr) > named("@close-group", close_paren))[to_val];

const auto call_def = spanned[nest[no_statement_ahead >> ident[set_callee] >>
         -(open_paren[set_parens] >
           named("an argument or ')'",
                 close_paren | ((arg[push_arg] >> *(x3::lit(',') > named("an argument after ','", arg[push_arg]))) >
                                named("@close-args", close_paren))))]];

const auto arg_def = spanned[((ident >> x3::lit('=')) > named(kExprKey, expr))[make_arg<ast::ArgKind::value>{}] |
                     ((ident >> x3::lit('~')) > named("a prior after '~'", call))[make_arg<ast::ArgKind::prior>{}] |
                     expr[make_arg<ast::ArgKind::positional>{}]];

const auto setting_def = spanned[(no_statement_ahead >> ident[set_setting_name]) >
                         named("'=' or '~' after the setting name",
                               (x3::lit('=') > named(kExprKey, expr))[set_setting_value] |
                                   (x3::lit('~') > named("a prior after '~'", call))[set_setting_prior]) >
                         named("<';' after the setting", x3::lit(';'))];

const auto block_def = spanned[open_brace > *setting[push_setting] > named("@close-brace", close_brace)];

const auto environment_def = spanned[keyword_parser("environment") > named("a name after 'environment'", ident) >
                             named("'=' after the environment name", x3::lit('=')) > named(kExprKey, expr) > semi_decl];

const auto expert_def = spanned[keyword_parser("expert") > named("a name after 'expert'", ident) >
                        named("'=' after the expert name", x3::lit('=')) > named(kExprKey, expr) > semi_decl];

const auto world_def = spanned[keyword_parser("world") > named("a name after 'world'", ident) >
                       named("'~' after the world-model name", x3::lit('~')) > named("a prior after '~'", call) >
                       semi_decl];

const auto policy_def = spanned[keyword_parser("policy") > named("a name after 'policy'", ident) >
                        named("'~' after the policy name", x3::lit('~')) > named("a prior after '~'", call) > semi_decl];

const auto couple_def = spanned[keyword_parser("couple") > named("a name after 'couple'", ident) >
                        named("'(' after the coupling name", open_paren) > named("the policy name after '('", ident) >
                        named("'|' between the policy and the world-model names", x3::lit('|')) >
                        named("the world-model name after '|'", ident) > named("@close-group", close_paren) >
                        named("'=' after ')'", x3::lit('=')) > named(kExprKey, expr) > semi_decl];

const auto schedule_def = spanned[keyword_parser("schedule") > named("a name after 'schedule'", ident) >
                          named("'=' after the schedule name", x3::lit('=')) > named(kExprKey, expr) > semi_decl];

const auto infer_def = spanned[(keyword_parser("infer") > named("an inference approach after 'infer'", ident[set_approach]) >
                        named("'{' or ';' after the inference approach", block[set_block] | x3::lit(';'))) >>
                       -optional_semicolon];

const auto plan_def = spanned[((keyword_parser("plan") > named("a planner after 'plan'", call[push_planner])) >>
                           *(x3::lit(',') > named("a planner after ','", call[push_planner]))) >
                      named("<',' or ';' after the planner", x3::lit(';'))];

const auto experiment_def = spanned[(keyword_parser("experiment") > named("'{' after 'experiment'", block[set_block])) >>
                            -optional_semicolon];

const auto sweep_axis_def = spanned[(no_statement_ahead >> ident[set_axis_key]) >
                            -(x3::lit('.') > named("a setting name after '.'", ident[set_axis_name])) >
                            named("'=' after the sweep axis", x3::lit('=')) > named(kExprKey, expr[push_axis_value]) >
                            *(x3::lit(',') > named(kExprKey, expr[push_axis_value])) >
                            named("<',' or ';' after the axis's value", x3::lit(';'))];

const auto sweep_def = spanned[(keyword_parser("sweep") > named("'{' after 'sweep'", open_brace) > *sweep_axis[push_axis] >
                                named("@close-brace", close_brace)) >>
                               -optional_semicolon];

const auto include_def = spanned[keyword_parser("include") >
                         named("a file name in double quotes after 'include'", string_lit[set_path]) >
                         named("<';' after the include", x3::lit(';'))];

const auto statement_def = environment[to_statement] | expert[to_statement] | world[to_statement] |
                           policy[to_statement] | couple[to_statement] | schedule[to_statement] |
                           infer[to_statement] | plan[to_statement] | experiment[to_statement] |
                           sweep[to_statement] | include[to_statement];

BOOST_SPIRIT_DEFINE(expr, term, unary, power, primary, call, arg, setting, block, environment, expert, world, policy,
                    couple, schedule, infer, plan, experiment, sweep_axis, sweep, include, statement)

// ---------------------------------------------------------------------------------------------
// 5. The driver

/// A syntax error turned into words, and how to carry on after it.
struct Recovery {
  It resume;              // the failure point (after trivia)
  bool in_place = false;  // a missing terminator: resume right at the failure point
  bool fatal = false;     // nothing more can be parsed in this file
};

/// Describes the expectation failure `which` at `where` inside the construct that began at
/// `start`, records it, and says how to resynchronise.
Recovery report_failure(State& st, It start, It where, const std::string& which) {
  Recovery r;
  It unterminated = nullptr;
  const It fail = skip_trivia(where, st.end, &unterminated);
  r.resume = fail;
  const Token prev = last_token_before(start, fail, st.end);
  const bool at_eof = fail == st.end;
  const bool newline_before =
      prev.valid() && std::find(prev.end, fail, '\n') != fail;  // the failure point starts a later line
  const Span after_prev = prev.valid() ? st.at(prev.end) : st.at(fail);
  const Span here = (at_eof || newline_before) ? after_prev : st.at(fail);
  std::vector<Note> notes;
  auto match_note = [&](char open) {
    for (auto it = st.open.rbegin(); it != st.open.rend(); ++it)
      if (**it == open) {
        notes.push_back({st.at(*it), fmt::format("to match this '{}'", open)});
        break;
      }
  };

  if (which == "@unterminated-comment") {
    add_error(st, st.at(where), "unterminated comment");
    r.fatal = true;
    return r;
  }
  if (unterminated) {  // the failure point is inside an unterminated comment: report that instead
    add_error(st, st.at(unterminated), "unterminated comment");
    r.fatal = true;
    return r;
  }
  std::string message;
  Span span = here;
  if (which == "@unterminated-string") {
    message = "unterminated string";
    span = st.at(where);
  } else if (which == "@bad-escape") {
    const char c = where + 1 != st.end ? where[1] : ' ';
    const auto u = static_cast<unsigned char>(c);
    message = u >= 0x20 && u < 0x7f ? fmt::format("unknown escape sequence '\\{}' in string", c)
                                    : fmt::format("unknown escape sequence '\\' followed by byte 0x{:02x}", u);
    span = st.at(where);
  } else if (which == "@bad-number") {
    message = fmt::format("malformed number {}", quote_token({where, static_cast<std::size_t>(token_end(where, st.end) - where)}));
    span = st.at(where);
  } else if (which == "@number-range") {
    message = fmt::format("number {} is out of range",
                          quote_token({where, static_cast<std::size_t>(token_end(where, st.end) - where)}));
    span = st.at(where);
  } else if (which == "@too-deep") {
    message = fmt::format("expression nested too deeply (more than {} levels)", kMaxNesting);
    span = st.at(where);
  } else if (which == "@too-long") {
    message = fmt::format("expression too long (more than {} operators in one statement)", kMaxOperators);
    span = st.at(where);
  } else if (which == "@expr") {
    message = prev.valid() ? fmt::format("expected an expression after {}",
                                         quote_token({prev.begin, static_cast<std::size_t>(prev.end - prev.begin)}))
                           : std::string("expected an expression");
  } else if (which == "@close-args") {
    message = "expected ',' or ')' after the argument";
    match_note('(');
  } else if (which == "@close-group") {
    message = "expected ')'";
    match_note('(');
  } else if (which == "@close-brace") {
    const bool statement_next = at_eof || is_statement_start(fail, st.base, st.end);
    message = statement_next ? "expected '}' at the end of the block" : "expected a setting (name = value;) or '}'";
    if (!statement_next) span = st.at(fail);  // point at the token that is not a setting
    match_note('{');
    r.in_place = statement_next;
  } else if (!which.empty() && which[0] == '<') {
    // A missing terminator: the caret goes just after the previous token, and when the next
    // token starts a new line the statement is taken as complete.
    message = "expected " + which.substr(1);
    span = after_prev;
    r.in_place = at_eof || (newline_before && (is_ident_start(*fail) || *fail == '}'));
  } else {
    message = "expected " + which;
    if (which.rfind("'~'", 0) == 0 && !at_eof && *fail == '=')
      notes.push_back({Span{}, which.find("policy") != std::string::npos
                                   ? "a prior is introduced with '~', as in 'policy pi ~ ifsc();'"
                                   : "a prior is introduced with '~', as in 'world M ~ ipomdp();'"});
  }
  if (at_eof) r.in_place = true;
  // A byte that cannot start any token is named, since it may not show in a terminal.
  if (!at_eof && (static_cast<unsigned char>(*fail) < 0x20 || static_cast<unsigned char>(*fail) >= 0x7f) &&
      message.rfind("expected", 0) == 0)
    message += fmt::format(", found byte 0x{:02x}", static_cast<unsigned char>(*fail));
  add_error(st, span, std::move(message), std::move(notes));
  return r;
}

/// Where to resume after an error in a statement that began at `start` and failed at `fail`:
/// after the `;` or the closing `}` that ends it, or before the next statement keyword that
/// starts a line.
It resync_statement(State& st, It start, const Recovery& r) {
  const It end = st.end;
  if (r.in_place && r.resume > start) return r.resume;
  int depth = 0;  // braces opened between the statement's start and the failure point
  for (It p = skip_trivia(start, end); p < r.resume && p != end; p = skip_trivia(token_end(p, end), end)) {
    if (*p == '{') ++depth;
    if (*p == '}' && depth > 0) --depth;
  }
  It p = r.resume;
  for (;;) {
    It unterminated = nullptr;
    p = skip_trivia(p, end, &unterminated);
    if (unterminated) return unterminated;  // the main loop reports it
    if (p == end) return end;
    if (p > start && is_statement_start(p, st.base, end)) return p;
    const It e = token_end(p, end);
    if (*p == '{') ++depth;
    if (*p == '}') {
      if (depth <= 1) return e;
      --depth;
    }
    if (*p == ';' && depth == 0) return e;
    p = e;
  }
}

/// Where to resume after an error in a setting: after its `;`, or before the `}` that closes
/// the block or the next statement keyword that starts a line.
It resync_setting(State& st, const Recovery& r) {
  const It end = st.end;
  if (r.in_place) return r.resume;
  int depth = 0;
  It p = r.resume;
  for (;;) {
    It unterminated = nullptr;
    p = skip_trivia(p, end, &unterminated);
    if (unterminated) return unterminated;
    if (p == end) return end;
    if (is_statement_start(p, st.base, end)) return p;
    const It e = token_end(p, end);
    if (*p == '{') ++depth;
    if (*p == '}') {
      if (depth == 0) return p;
      --depth;
    }
    if (*p == ';' && depth == 0) return e;
    p = e;
  }
}

/// The setting rule recovers from its own errors so that one bad setting does not hide the
/// others of its block: record, skip to the end of the setting, accept (the broken setting has
/// no span and is dropped by the block).
struct setting_class {
  template <class Iterator, class Exception, class Context>
  x3::error_handler_result on_error(Iterator& first, const Iterator&, const Exception& x, const Context& ctx) const {
    State& st = state_of(ctx);
    if (st.shared.stop) return x3::error_handler_result::rethrow;
    const Recovery r = report_failure(st, first, x.where(), x.which());
    if (r.fatal || st.shared.stop) {
      st.shared.stop = st.shared.stop || r.fatal;
      return x3::error_handler_result::rethrow;
    }
    while (!st.open.empty() && *st.open.back() != '{') st.open.pop_back();
    first = resync_setting(st, r);
    return x3::error_handler_result::accept;
  }

};

// Checks that need a whole argument list: positional arguments come first, no name twice.
void check_expr(State& st, const ast::Expr& e);

void check_args(State& st, const std::vector<ast::Arg>& args, bool settings) {
  const ast::Arg* first_named = nullptr;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const ast::Arg& a = args[i];
    if (a.kind == ast::ArgKind::positional) {
      if (first_named)
        add_error(st, a.span, "positional argument after a named argument",
                  {{first_named->span, "the first named argument is here"}});
    } else {
      if (!first_named) first_named = &a;
      for (std::size_t j = 0; j < i; ++j)
        if (args[j].kind != ast::ArgKind::positional && args[j].name.name == a.name.name) {
          add_error(st, a.name.span,
                    fmt::format("duplicate {} '{}'", settings ? "setting" : "argument", a.name.name),
                    {{args[j].name.span, "first given here"}});
          break;
        }
    }
    check_expr(st, a.value);
  }
}

void check_call(State& st, const ast::Call& c) { check_args(st, c.args, false); }

void check_expr(State& st, const ast::Expr& e) {
  std::visit(ast::overloaded{[&](const ast::Call& c) { check_call(st, c); },
                             [&](const ast::Negate& n) { check_expr(st, *n.operand); },
                             [&](const ast::Binary& b) {
                               check_expr(st, *b.lhs);
                               check_expr(st, *b.rhs);
                             },
                             [](const auto&) {}},
             e.node);
}

void check_statement(State& st, const ast::Statement& s) {
  std::visit(ast::overloaded{[&](const ast::EnvironmentDecl& d) { check_expr(st, d.value); },
                             [&](const ast::ExpertDecl& d) { check_expr(st, d.value); },
                             [&](const ast::WorldDecl& d) { check_call(st, d.prior); },
                             [&](const ast::PolicyDecl& d) { check_call(st, d.prior); },
                             [&](const ast::CoupleDecl& d) { check_expr(st, d.value); },
                             [&](const ast::ScheduleDecl& d) { check_expr(st, d.value); },
                             [&](const ast::InferDecl& d) {
                               if (d.block) check_args(st, d.block->settings, true);
                             },
                             [&](const ast::PlanDecl& d) {
                               for (const ast::Call& c : d.planners) check_call(st, c);
                             },
                             [&](const ast::ExperimentDecl& d) { check_args(st, d.block.settings, true); },
                             [&](const ast::SweepDecl& d) {
                               for (const ast::SweepAxis& a : d.axes)
                                 for (const ast::Expr& v : a.values) check_expr(st, v);
                             },
                             [](const ast::IncludeDecl&) {}},
             s.node);
}

void report_unknown_statement(State& st, It p) {
  const It e = token_end(p, st.end);
  const std::string_view word(p, static_cast<std::size_t>(e - p));
  std::vector<Note> notes;
  std::string message;
  if (is_ident_start(*p)) {
    if (auto m = closest_match(word, ast::kStatementKeywords)) {
      message = fmt::format("unknown statement keyword '{}'; did you mean '{}'?", word, *m);
    } else {
      message = fmt::format("unknown statement keyword {}", quote_token(word));
    }
  } else {
    message = fmt::format("expected a statement, found {}", quote_token(word));
  }
  if (message.find("did you mean") == std::string::npos)
    notes.push_back({Span{}, "a statement starts with one of: environment, expert, world, policy, couple, schedule, "
                             "infer, plan, experiment, sweep, include"});
  add_error(st, st.at(p), std::move(message), std::move(notes));
}

std::vector<ast::Statement> parse_statements(Shared& sh, FileId file);

void expand_include(State& st, ast::IncludeDecl& inc) {
  Shared& sh = st.shared;
  SourceManager& sm = sh.sources;
  const std::string& written = inc.path.value;
  if (written.empty()) {
    add_error(st, inc.path.span, "empty file name in include");
    return;
  }
  std::string why;
  const std::optional<FileId> id = sm.load_relative(st.file, written, &why);
  if (!id) {
    const std::string looked = (std::filesystem::path(sm.name(st.file)).parent_path() / written).lexically_normal().string();
    if (why == "No such file or directory")
      add_error(st, inc.path.span, fmt::format("included file '{}' not found (looked for '{}')", written, looked));
    else
      add_error(st, inc.path.span, fmt::format("cannot read included file '{}': {}", written, why));
    return;
  }
  auto on_stack = std::find(sh.include_stack.begin(), sh.include_stack.end(), *id);
  if (on_stack != sh.include_stack.end()) {
    std::string chain;
    for (auto it = on_stack; it != sh.include_stack.end(); ++it) chain += sm.name(*it) + " -> ";
    chain += sm.name(*id);
    add_error(st, inc.path.span, fmt::format("include cycle: {}", chain));
    return;
  }
  if (static_cast<int>(sh.include_stack.size()) >= kMaxIncludeDepth) {
    add_error(st, inc.path.span, fmt::format("includes nested too deeply (more than {} levels)", kMaxIncludeDepth));
    return;
  }
  sm.set_included_from(*id, inc.path.span);
  inc.file = *id;
  inc.statements = parse_statements(sh, *id);
}

std::vector<ast::Statement> parse_statements(Shared& sh, FileId file) {
  const std::string_view text = sh.sources.text(file);
  State st{sh, file, text.data(), text.data() + text.size(), {}, 0, 0};
  sh.include_stack.push_back(file);
  std::vector<ast::Statement> out;
  const auto parser = x3::with<state_tag>(st)[statement];
  It p = st.base;
  while (!sh.stop) {
    It unterminated = nullptr;
    p = skip_trivia(p, st.end, &unterminated);
    if (unterminated) {
      add_error(st, st.at(unterminated), "unterminated comment");
      break;
    }
    if (p == st.end) break;
    const It start = p;
    st.start_statement();
    ast::Statement s;
    try {
      if (x3::phrase_parse(p, st.end, parser, skipper, s, x3::skip_flag::dont_post_skip)) {
        check_statement(st, s);
        if (auto* inc = s.as<ast::IncludeDecl>(); inc && sh.options.follow_includes) expand_include(st, *inc);
        out.push_back(std::move(s));
        continue;
      }
      report_unknown_statement(st, start);
      p = resync_statement(st, start, Recovery{start});
    } catch (const Failure& x) {
      if (sh.stop) break;
      const Recovery r = report_failure(st, start, x.where(), x.which());
      if (r.fatal) break;
      p = resync_statement(st, start, r);
    }
    if (p <= start) p = token_end(start, st.end);  // always make progress
  }
  sh.include_stack.pop_back();
  return out;
}

}  // namespace

ParseResult parse(SourceManager& sources, FileId root, const ParseOptions& options) {
  ParseResult result;
  Shared sh{sources, result.diagnostics, options, {}, false};
  if (sh.options.max_errors == 0) sh.options.max_errors = 1;
  result.spec.file = root;
  result.spec.statements = parse_statements(sh, root);
  return result;
}

ParseResult parse_file(SourceManager& sources, const std::filesystem::path& path, const ParseOptions& options) {
  std::string why;
  const std::optional<FileId> id = sources.load(path, &why);
  if (!id) throw UsageError(fmt::format("cannot read spec file '{}': {}", path.string(), why));
  return parse(sources, *id, options);
}

ast::Spec parse_or_throw(SourceManager& sources, FileId root, const ParseOptions& options) {
  ParseResult r = parse(sources, root, options);
  if (!r.ok()) throw SpecError(sources, std::move(r.diagnostics));
  return std::move(r.spec);
}

std::optional<ast::Expr> parse_expression(SourceManager& sources, FileId file, std::vector<Diagnostic>& diagnostics) {
  Shared sh{sources, diagnostics, ParseOptions{}, {file}, false};
  const std::string_view text = sources.text(file);
  State st{sh, file, text.data(), text.data() + text.size(), {}, 0, 0};
  const std::size_t errors_before = error_count(diagnostics);
  const auto parser = x3::with<state_tag>(st)[expr];
  It p = st.base;
  ast::Expr e;
  try {
    if (!x3::phrase_parse(p, st.end, parser, skipper, e, x3::skip_flag::dont_post_skip)) {
      const It q = skip_trivia(p, st.end);
      add_error(st, st.at(q), q == st.end ? std::string("expected an expression")
                                          : fmt::format("expected an expression, found {}",
                                                        quote_token({q, static_cast<std::size_t>(token_end(q, st.end) - q)})));
      return std::nullopt;
    }
    It unterminated = nullptr;
    const It q = skip_trivia(p, st.end, &unterminated);
    if (unterminated) {
      add_error(st, st.at(unterminated), "unterminated comment");
    } else if (q != st.end) {
      add_error(st, st.at(q), fmt::format("unexpected {} after the expression",
                                          quote_token({q, static_cast<std::size_t>(token_end(q, st.end) - q)})));
    }
    check_expr(st, e);
  } catch (const Failure& x) {
    report_failure(st, st.base, x.where(), x.which());
  }
  if (error_count(diagnostics) > errors_before) return std::nullopt;
  return e;
}

}  // namespace ppi::lang
