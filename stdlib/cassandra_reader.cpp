// Reader for Cassandra's .POMDP format; the accepted language is described in docs/formats.md.
//
// Design: a lazy lexer with one token of lookahead, and a recursive-descent reader that applies
// each entry as soon as it is parsed. T and O are held as one sparse row per (action, state),
// sorted by column, so overrides are cheap and no dense S×S matrix is ever built. R(s,a,s',o)
// entries are kept as rules indexed by their wildcard pattern and reduced to R(s,a) at the end.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "runtime/diagnostic.hpp"
#include "runtime/text.hpp"
#include "stdlib/cassandra.hpp"
#include "stdlib/cassandra_detail.hpp"

namespace ppi {
namespace {

using namespace cassandra_detail;

// ---------------------------------------------------------------------------------------------
// Lexer

enum class Tok { Colon, Star, Number, Word, End };

struct Token {
  Tok kind = Tok::End;
  std::string_view text;
  int line = 1;
  int col = 1;
  double number = 0.0;   // value of a Number
  bool integer = false;  // Number written as [+-]?digits
};

std::string describe(const Token& t) {
  return t.kind == Tok::End ? std::string("end of file") : fmt::format("'{}'", t.text);
}

std::string plural(long long n, std::string_view word) { return fmt::format("{} {}{}", n, word, n == 1 ? "" : "s"); }

bool is_control(char c) {
  const auto u = static_cast<unsigned char>(c);
  return (u < 0x20 && c != ' ' && c != '\t' && c != '\n' && c != '\r' && c != '\f' && c != '\v') || u == 0x7f;
}

class Lexer {
 public:
  Lexer(std::string_view text, const std::string& name) : text_(text), name_(name) {}

  const Token& peek() {
    if (!has_peek_) {
      peeked_ = lex();
      has_peek_ = true;
    }
    return peeked_;
  }

  Token next() {
    peek();
    has_peek_ = false;
    return peeked_;
  }

  [[noreturn]] void fail(int line, int col, const std::string& message) const {
    throw InputError(SourcePos{name_, line, col}, message, source_line_of(text_, line));
  }
  [[noreturn]] void fail(const Token& t, const std::string& message) const { fail(t.line, t.col, message); }

 private:
  Token lex() {
    const std::size_t n = text_.size();
    for (;;) {
      if (pos_ >= n) {
        Token end;  // just after the last token, so "found end of file" points past it
        end.line = last_line_;
        end.col = last_end_col_ + 1;
        return end;
      }
      const char c = text_[pos_];
      if (c == '\n') {
        ++pos_;
        ++line_;
        line_start_ = pos_;
      } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
        ++pos_;
      } else if (c == '#') {
        while (pos_ < n && text_[pos_] != '\n') ++pos_;
      } else {
        break;
      }
    }
    Token t;
    t.line = line_;
    t.col = static_cast<int>(pos_ - line_start_) + 1;
    const char c = text_[pos_];
    if (is_control(c))
      fail(t, fmt::format("unexpected control character (byte 0x{:02x})", static_cast<unsigned char>(c)));
    if (c == ':' || c == '*') {
      t.kind = c == ':' ? Tok::Colon : Tok::Star;
      t.text = text_.substr(pos_, 1);
      ++pos_;
    } else {
      const std::size_t begin = pos_;
      while (pos_ < n && !is_separator(text_[pos_]) && !is_control(text_[pos_])) ++pos_;
      t.text = text_.substr(begin, pos_ - begin);
      t.kind = is_number_text(t.text, &t.integer) ? Tok::Number : Tok::Word;
      if (t.kind == Tok::Number) t.number = parse_double(t);
    }
    last_line_ = t.line;
    last_end_col_ = t.col + static_cast<int>(t.text.size()) - 1;
    return t;
  }

  double parse_double(const Token& t) const {
    std::string_view s = t.text;
    if (s.front() == '+') s.remove_prefix(1);
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec == std::errc::result_out_of_range) {
      // from_chars reports both overflow and underflow to zero; strtod tells them apart.
      v = std::strtod(std::string(s).c_str(), nullptr);
      if (!std::isfinite(v)) fail(t, fmt::format("number '{}' is too large", t.text));
    } else if (ec != std::errc() || ptr != s.data() + s.size()) {
      fail(t, fmt::format("'{}' is not a number", t.text));
    }
    return v;
  }

  std::string_view text_;
  const std::string& name_;
  std::size_t pos_ = 0;
  std::size_t line_start_ = 0;
  int line_ = 1;
  int last_line_ = 1;
  int last_end_col_ = 0;
  Token peeked_;
  bool has_peek_ = false;
};

// ---------------------------------------------------------------------------------------------
// Tables

struct StringHash {
  using is_transparent = void;
  std::size_t operator()(std::string_view s) const { return std::hash<std::string_view>{}(s); }
};

/// Declared states, actions or observations. A count-only declaration keeps just the count; its
/// names "0", "1", ... are made at the end, so a large count costs nothing until the file is valid.
struct Names {
  std::vector<std::string> names;
  std::unordered_map<std::string, int, StringHash, std::equal_to<>> index;
  bool declared = false;
  bool numbered = false;
  int count = 0;
  int size() const { return count; }
  std::string name(int i) const { return numbered ? std::to_string(i) : names[static_cast<std::size_t>(i)]; }
  std::vector<std::string> take_names() {
    if (numbered) {
      names.reserve(static_cast<std::size_t>(count));
      for (int i = 0; i < count; ++i) names.push_back(std::to_string(i));
    }
    return std::move(names);
  }
};

/// One row of T (a, s → s') or O (a, s' → o): nonzeros sorted by column, and the position of the
/// tag of the last entry that wrote to it (line 0: never written).
struct Row {
  std::vector<std::pair<int, double>> e;
  int line = 0;
  int col = 0;
};

struct Table {
  int actions = 0, rows = 0, cols = 0;
  std::vector<Row> data;  // index a * rows + r
  Row& row(int a, int r) { return data[static_cast<std::size_t>(a) * static_cast<std::size_t>(rows) + r]; }
};

/// An R(a, s, s', o) entry; -1 stands for '*'.
struct RKey {
  int a, s, sp, o;
  bool operator==(const RKey&) const = default;
};
struct RKeyHash {
  std::size_t operator()(const RKey& k) const {
    std::uint64_t h = 0x9e3779b97f4a7c15ULL;
    for (int v : {k.a, k.s, k.sp, k.o}) {
      h ^= static_cast<std::uint64_t>(static_cast<std::uint32_t>(v)) + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
      h *= 0xff51afd7ed558ccdULL;
    }
    return static_cast<std::size_t>(h ^ (h >> 33));
  }
};
struct RVal {
  double value = 0.0;
  std::uint64_t seq = 0;  // number of the R: entry that set it; later entries win
};
using RuleMap = std::unordered_map<RKey, RVal, RKeyHash>;

// Wildcard pattern bits of an R rule.
constexpr int kWildA = 1, kWildS = 2, kWildSp = 4, kWildO = 8;

// ---------------------------------------------------------------------------------------------
// Reader

class Reader {
 public:
  Reader(std::string_view text, const std::string& name) : lex_(text, name) {}

  Pomdp run() {
    if (lex_.peek().kind == Tok::End) lex_.fail(1, 1, "file is empty");
    while (lex_.peek().kind != Tok::End) statement();
    return finish();
  }

 private:
  // --- statements ------------------------------------------------------------------------------

  static bool is_statement_keyword(std::string_view w) {
    return w == "discount" || w == "values" || w == "states" || w == "actions" || w == "observations" || w == "start" ||
           w == "T" || w == "O" || w == "R";
  }

  void statement() {
    const Token t = lex_.next();
    if (t.kind == Tok::Word) {
      if (t.text == "discount") return discount(t);
      if (t.text == "values") return values(t);
      if (t.text == "states") return declaration(t, states_, "state");
      if (t.text == "actions") return declaration(t, actions_, "action");
      if (t.text == "observations") return declaration(t, observations_, "observation");
      if (t.text == "start") return start(t);
      if (t.text == "T") return transition(t);
      if (t.text == "O") return observation(t);
      if (t.text == "R") return reward(t);
    }
    lex_.fail(t, fmt::format("unexpected token '{}'", t.text));
  }

  void expect_colon(const Token& after) {
    const Token c = lex_.next();
    if (c.kind != Tok::Colon) lex_.fail(c, fmt::format("expected ':' after '{}'", after.text));
  }

  void discount(const Token& t) {
    if (discount_) lex_.fail(t, "'discount:' is given twice");
    expect_colon(t);
    const Token n = expect_number("a number after 'discount:'");
    if (!(n.number >= 0.0 && n.number <= 1.0)) lex_.fail(n, fmt::format("discount {} is outside [0, 1]", n.text));
    discount_ = n.number;
  }

  void values(const Token& t) {
    if (values_seen_) lex_.fail(t, "'values:' is given twice");
    expect_colon(t);
    const Token w = lex_.next();
    if (w.kind == Tok::Word && w.text == "reward")
      cost_ = false;
    else if (w.kind == Tok::Word && w.text == "cost")
      cost_ = true;
    else
      lex_.fail(w, fmt::format("expected 'reward' or 'cost' after 'values:', found {}", describe(w)));
    values_seen_ = true;
  }

  void declaration(const Token& t, Names& n, const std::string& kind) {
    const std::string keyword = fmt::format("'{}:'", t.text);
    if (entries_started_) lex_.fail(t, fmt::format("{} must come before the first T:, O: or R: entry", keyword));
    if (n.declared) lex_.fail(t, fmt::format("{} is given twice", keyword));
    expect_colon(t);
    std::optional<Token> count_token;
    long long count = 0;
    if (lex_.peek().kind == Tok::Number) {
      const Token c = lex_.next();
      count_token = c;
      count = parse_count(c, kind);
    } else if (lex_.peek().kind != Tok::Word || is_statement_keyword(lex_.peek().text)) {
      lex_.fail(lex_.peek(),
                fmt::format("expected a count or a list of names after {}, found {}", keyword, describe(lex_.peek())));
    }
    while (lex_.peek().kind == Tok::Word && !is_statement_keyword(lex_.peek().text)) {
      const Token w = lex_.next();
      if (is_reserved_word(w.text))
        lex_.fail(w, fmt::format("'{}' is a reserved word and cannot name {} {}", w.text, article(kind), kind));
      if (!is_valid_name(w.text)) lex_.fail(w, fmt::format("'{}' is not a valid {} name", w.text, kind));
      if (static_cast<long long>(n.names.size()) >= kMaxCount)
        lex_.fail(w, fmt::format("too many {}s (the limit is {})", kind, kMaxCount));
      if (!n.index.emplace(std::string(w.text), static_cast<int>(n.names.size())).second)
        lex_.fail(w, fmt::format("duplicate {} name '{}'", kind, w.text));
      n.names.emplace_back(w.text);
    }
    if (count_token && !n.names.empty() && static_cast<long long>(n.names.size()) != count)
      lex_.fail(*count_token, fmt::format("{} declares {} but lists {}", keyword, plural(count, kind),
                                          plural(static_cast<long long>(n.names.size()), "name")));
    n.numbered = n.names.empty();
    n.count = n.numbered ? static_cast<int>(count) : static_cast<int>(n.names.size());
    n.declared = true;
    check_size(t);
  }

  static std::string_view article(std::string_view kind) {
    return kind.front() == 'a' || kind.front() == 'o' ? "an" : "a";
  }

  long long parse_count(const Token& c, const std::string& kind) {
    if (!c.integer) lex_.fail(c, fmt::format("{} count '{}' is not a whole number", kind, c.text));
    std::string_view s = c.text;
    if (s.front() == '+') s.remove_prefix(1);
    long long v = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec == std::errc::result_out_of_range || (ec == std::errc() && v > kMaxCount))
      lex_.fail(c, fmt::format("{} count {} is too large (the limit is {})", kind, c.text, kMaxCount));
    if (ec != std::errc() || ptr != s.data() + s.size()) lex_.fail(c, fmt::format("'{}' is not a number", c.text));
    if (v < 1) lex_.fail(c, fmt::format("{} count must be at least 1, not {}", kind, c.text));
    return v;
  }

  /// The reader keeps one row per state-action pair for T and O and a dense S×A reward matrix,
  /// so the products are bounded too (this also keeps every index within int).
  void check_size(const Token& t) {
    const long long S = states_.size(), A = actions_.size(), Z = observations_.size();
    if (states_.declared && actions_.declared && S * A > kMaxStateActions)
      lex_.fail(t, fmt::format("{} and {} make {} state-action pairs, more than the limit of {}", plural(S, "state"),
                               plural(A, "action"), S * A, kMaxStateActions));
    if (observations_.declared && actions_.declared && Z * A > kMaxObservationActions)
      lex_.fail(t, fmt::format("{} and {} make {} observation-action pairs, more than the limit of {}",
                               plural(Z, "observation"), plural(A, "action"), Z * A, kMaxObservationActions));
  }

  void start(const Token& t) {
    if (entries_started_) lex_.fail(t, "'start' must come before the first T:, O: or R: entry");
    if (start_token_) lex_.fail(t, "'start' is given twice");
    if (!states_.declared) lex_.fail(t, "'start' comes before the 'states:' declaration");
    start_token_ = t;
    const int S = states_.size();
    const Token& p = lex_.peek();
    if (p.kind == Tok::Word && (p.text == "include" || p.text == "exclude")) {
      const Token w = lex_.next();
      expect_colon(w);
      const bool include = w.text == "include";
      Eigen::VectorXd b = Eigen::VectorXd::Constant(S, include ? 0.0 : 1.0);
      auto in_list = [&] {
        const Token& n = lex_.peek();
        return (n.kind == Tok::Word && !is_statement_keyword(n.text)) || n.kind == Tok::Number || n.kind == Tok::Star;
      };
      if (!in_list())
        lex_.fail(lex_.peek(),
                  fmt::format("expected a state after 'start {}:', found {}", w.text, describe(lex_.peek())));
      while (in_list()) b[resolve(lex_.next(), states_, "state", false)] = include ? 1.0 : 0.0;
      const double total = b.sum();
      if (total == 0.0) lex_.fail(t, "'start exclude:' excludes every state");
      start_ = b / total;
      return;
    }
    if (p.kind != Tok::Colon) lex_.fail(p, "expected ':', 'include' or 'exclude' after 'start'");
    lex_.next();
    const Token& q = lex_.peek();
    if (q.kind == Tok::Word && q.text == "uniform") {
      lex_.next();
      start_ = Eigen::VectorXd::Constant(S, 1.0 / S);
      return;
    }
    if (q.kind == Tok::Word && !is_statement_keyword(q.text) && !looks_numeric(q.text)) {
      const Token s = lex_.next();
      start_ = Eigen::VectorXd::Zero(S);
      (*start_)[resolve(s, states_, "state", false)] = 1.0;
      return;
    }
    if (q.kind != Tok::Number) {
      Token unused;
      next_number(unused);  // reports 'nan' and malformed numbers precisely
      lex_.fail(q, fmt::format("expected the start distribution after 'start:', found {}", describe(q)));
    }
    const Token first = lex_.next();
    if (first.integer && lex_.peek().kind != Tok::Number && (S > 1 || first.number == 0.0)) {
      // A lone whole number names a start state by index (when it cannot be a 1-entry vector).
      start_ = Eigen::VectorXd::Zero(S);
      (*start_)[resolve(first, states_, "state", false)] = 1.0;
      return;
    }
    Eigen::VectorXd b(S);
    b[0] = probability(first);
    for (int i = 1; i < S; ++i) {
      Token v;
      if (!next_number(v))
        lex_.fail(lex_.peek(), fmt::format("expected {} in the start distribution, found {}", plural(S, "number"), i));
      b[i] = probability(v);
    }
    no_more_numbers([&] { return fmt::format("too many numbers: expected {} in the start distribution", S); });
    const double sum = b.sum();
    if (std::abs(sum - 1.0) > kSumTolerance)
      lex_.fail(t, fmt::format("start distribution sums to {:.10g}, not 1", sum));
    if (std::abs(sum - 1.0) > kExactTolerance) b /= sum;
    start_ = std::move(b);
  }

  // --- references and numbers ----------------------------------------------------------------

  /// Index of a state/action/observation token; -1 for '*' when wildcards are allowed.
  int resolve(const Token& t, const Names& n, std::string_view kind, bool allow_star = true) {
    switch (t.kind) {
      case Tok::Star:
        if (!allow_star) lex_.fail(t, "a wildcard '*' is not allowed here");
        return -1;
      case Tok::Number: {
        if (!t.integer) break;
        std::string_view s = t.text;
        if (s.front() == '+') s.remove_prefix(1);
        long long v = -1;
        const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        if (ec != std::errc() || v < 0 || v >= n.size())
          lex_.fail(
              t, fmt::format("{} index {} is out of range (the problem has {})", kind, t.text, plural(n.size(), kind)));
        return static_cast<int>(v);
      }
      case Tok::Word: {
        const auto it = n.index.find(t.text);
        if (it == n.index.end()) lex_.fail(t, fmt::format("unknown {} name '{}'", kind, t.text));
        return it->second;
      }
      default:
        break;
    }
    lex_.fail(t, fmt::format("expected {} {} name or index, found {}", article(kind), kind, describe(t)));
  }

  static bool looks_numeric(std::string_view w) {
    const char c = w.front();
    if ((c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.') return true;
    std::string lower;
    for (char ch : w) lower += static_cast<char>(ch >= 'A' && ch <= 'Z' ? ch - 'A' + 'a' : ch);
    return lower == "nan" || lower == "inf" || lower == "infinity";
  }

  /// Consumes the next token when it is a number. A word that was meant as a number ('nan',
  /// 'inf', '1.2.3', '1e') is an error here; any other token is left for the caller to report.
  bool next_number(Token& out) {
    const Token& p = lex_.peek();
    if (p.kind == Tok::Number) {
      out = lex_.next();
      return true;
    }
    if (p.kind == Tok::Word && looks_numeric(p.text)) {
      const char c = p.text.front();
      const bool nonfinite = !((c >= '0' && c <= '9') || c == '.' ||
                               ((c == '+' || c == '-') && p.text.size() > 1 &&
                                ((p.text[1] >= '0' && p.text[1] <= '9') || p.text[1] == '.')));
      lex_.fail(p, fmt::format("'{}' is not a {}number", p.text, nonfinite ? "finite " : ""));
    }
    return false;
  }

  Token expect_number(const std::string& what) {
    Token v;
    if (!next_number(v)) lex_.fail(lex_.peek(), fmt::format("expected {}, found {}", what, describe(lex_.peek())));
    return v;
  }

  double probability(const Token& t) {
    if (t.number < 0.0) lex_.fail(t, fmt::format("probability {} is negative", t.text));
    if (t.number > 1.0 + kSumTolerance) lex_.fail(t, fmt::format("probability {} is greater than 1", t.text));
    return t.number;
  }

  /// Fails with `message()` (built only then) when a number follows what was just read.
  template <class F>
  void no_more_numbers(F&& message) {
    if (lex_.peek().kind == Tok::Number) lex_.fail(lex_.peek(), message());
  }

  /// Reads `n` numbers of a row into `buf`; `probabilities` checks each is in [0, 1].
  void read_row(int n, bool probabilities, std::vector<double>& buf) {
    buf.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      Token v;
      if (!next_number(v))
        lex_.fail(lex_.peek(), fmt::format("expected {} in this row, found {}", plural(n, "number"), i));
      buf[static_cast<std::size_t>(i)] = probabilities ? probability(v) : v.number;
    }
    no_more_numbers([&] { return fmt::format("too many numbers: expected {} in this row", n); });
  }

  /// Reads row `r` of a `rows`×`cols` matrix (numbers count across rows for the error message).
  void read_matrix_row(int r, int rows, int cols, bool probabilities, std::vector<double>& buf) {
    buf.resize(static_cast<std::size_t>(cols));
    const long long total = static_cast<long long>(rows) * cols;
    for (int c = 0; c < cols; ++c) {
      Token v;
      if (!next_number(v))
        lex_.fail(lex_.peek(), fmt::format("matrix ends early: expected {}, found {}", plural(total, "number"),
                                           static_cast<long long>(r) * cols + c));
      buf[static_cast<std::size_t>(c)] = probabilities ? probability(v) : v.number;
    }
    if (r == rows - 1)
      no_more_numbers([&] { return fmt::format("too many numbers: expected {} in this matrix", total); });
  }

  // --- T and O -------------------------------------------------------------------------------

  void begin_entries(const Token& tag) {
    if (entries_started_) return;
    for (const auto& [names, keyword] : {std::pair<const Names*, const char*>{&states_, "states:"},
                                         {&actions_, "actions:"},
                                         {&observations_, "observations:"}})
      if (!names->declared)
        lex_.fail(tag, fmt::format("'{}:' entry comes before the '{}' declaration", tag.text, keyword));
    const int S = states_.size(), A = actions_.size(), Z = observations_.size();
    trans_ = Table{A, S, S, std::vector<Row>(static_cast<std::size_t>(A) * S)};
    obs_ = Table{A, S, Z, std::vector<Row>(static_cast<std::size_t>(A) * S)};
    if (!start_) start_ = Eigen::VectorXd::Constant(S, 1.0 / S);
    entries_started_ = true;
  }

  void grow(std::size_t added, const Token& tag) {
    if (added > kMaxNonzeros - nonzeros_)
      lex_.fail(tag, fmt::format("too many nonzero probabilities (the limit is {})", kMaxNonzeros));
    nonzeros_ += added;
  }

  void touch(Row& row, const Token& tag) {
    row.line = tag.line;
    row.col = tag.col;
  }

  void set_cell(Row& row, int c, double v, const Token& tag) {
    auto it = std::lower_bound(row.e.begin(), row.e.end(), c, [](const auto& p, int col) { return p.first < col; });
    if (it != row.e.end() && it->first == c) {
      if (v == 0.0) {
        row.e.erase(it);
        --nonzeros_;
      } else {
        it->second = v;
      }
    } else if (v != 0.0) {
      grow(1, tag);
      row.e.insert(it, {c, v});
    }
  }

  void assign_row(Row& row, const std::vector<std::pair<int, double>>& nz, const Token& tag) {
    nonzeros_ -= row.e.size();
    row.e.clear();
    grow(nz.size(), tag);
    row.e = nz;
    touch(row, tag);
  }

  static std::vector<std::pair<int, double>> nonzeros_of(const std::vector<double>& dense) {
    std::vector<std::pair<int, double>> nz;
    for (std::size_t i = 0; i < dense.size(); ++i)
      if (dense[i] != 0.0) nz.emplace_back(static_cast<int>(i), dense[i]);
    return nz;
  }

  static std::vector<std::pair<int, double>> constant_row(int cols, double v) {
    std::vector<std::pair<int, double>> nz;
    nz.reserve(static_cast<std::size_t>(cols));
    for (int c = 0; c < cols; ++c) nz.emplace_back(c, v);
    return nz;
  }

  template <class F>
  static void for_each(int index, int count, F&& f) {
    if (index >= 0) return f(index);
    for (int i = 0; i < count; ++i) f(i);
  }

  /// `X: a : r : c p` with any of a, r, c possibly '*' (-1).
  void set_entry(Table& t, int a, int r, int c, double v, const Token& tag) {
    std::optional<std::vector<std::pair<int, double>>> fill;
    if (c < 0) fill = v == 0.0 ? std::vector<std::pair<int, double>>{} : constant_row(t.cols, v);
    for_each(a, t.actions, [&](int ai) {
      for_each(r, t.rows, [&](int ri) {
        Row& row = t.row(ai, ri);
        if (fill) {
          assign_row(row, *fill, tag);
        } else {
          set_cell(row, c, v, tag);
          touch(row, tag);
        }
      });
    });
  }

  void set_rows(Table& t, int a, int r, const std::vector<std::pair<int, double>>& nz, const Token& tag) {
    for_each(a, t.actions, [&](int ai) { for_each(r, t.rows, [&](int ri) { assign_row(t.row(ai, ri), nz, tag); }); });
  }

  void transition(const Token& tag) { prob_entry(tag, trans_, true); }
  void observation(const Token& tag) { prob_entry(tag, obs_, false); }

  /// T: and O: entries share one grammar; only the column set and the allowed keywords differ.
  void prob_entry(const Token& tag, Table& table, bool is_t) {
    begin_entries(tag);
    expect_colon(tag);
    const Names& col_names = is_t ? states_ : observations_;
    const std::string_view col_kind = is_t ? "state" : "observation";
    const int a = resolve(lex_.next(), actions_, "action");
    if (lex_.peek().kind == Tok::Colon) {
      lex_.next();
      const int r = resolve(lex_.next(), states_, "state");
      if (lex_.peek().kind == Tok::Colon) {
        lex_.next();
        const int c = resolve(lex_.next(), col_names, col_kind);
        const Token v = expect_number("a probability");
        const double p = probability(v);
        no_more_numbers([&] { return fmt::format("unexpected number '{}' after the probability", lex_.peek().text); });
        set_entry(table, a, r, c, p, tag);
        return;
      }
      const Token& k = lex_.peek();
      if (k.kind == Tok::Word && k.text == "uniform") {
        lex_.next();
        set_rows(table, a, r, constant_row(table.cols, 1.0 / table.cols), tag);
      } else if (k.kind == Tok::Word && k.text == "reset") {
        if (!is_t) lex_.fail(k, "'reset' is only allowed for a transition row ('T: a : s reset')");
        lex_.next();
        std::vector<double> dense(start_->data(), start_->data() + start_->size());
        set_rows(table, a, r, nonzeros_of(dense), tag);
      } else if (k.kind == Tok::Word && k.text == "identity") {
        lex_.fail(k, is_t ? "'identity' needs a whole matrix ('T: a identity'), not a row"
                          : "'identity' is only allowed for a transition matrix ('T: a identity')");
      } else {
        read_row(table.cols, true, buf_);
        set_rows(table, a, r, nonzeros_of(buf_), tag);
      }
      return;
    }
    const Token& k = lex_.peek();
    if (k.kind == Tok::Word && k.text == "uniform") {
      lex_.next();
      set_rows(table, a, -1, constant_row(table.cols, 1.0 / table.cols), tag);
    } else if (k.kind == Tok::Word && k.text == "identity") {
      if (!is_t) lex_.fail(k, "'identity' is only allowed for a transition matrix ('T: a identity')");
      lex_.next();
      for (int r = 0; r < table.rows; ++r) set_rows(table, a, r, {{r, 1.0}}, tag);
    } else if (k.kind == Tok::Word && k.text == "reset") {
      lex_.fail(k, is_t ? "'reset' is only allowed for a single row ('T: a : s reset')"
                        : "'reset' is only allowed for a transition row ('T: a : s reset')");
    } else {
      for (int r = 0; r < table.rows; ++r) {
        read_matrix_row(r, table.rows, table.cols, true, buf_);
        set_rows(table, a, r, nonzeros_of(buf_), tag);
      }
    }
  }

  // --- R -------------------------------------------------------------------------------------

  void add_rule(int a, int s, int sp, int o, double v) {
    const int mask = (a < 0 ? kWildA : 0) | (s < 0 ? kWildS : 0) | (sp < 0 ? kWildSp : 0) | (o < 0 ? kWildO : 0);
    rules_[static_cast<std::size_t>(mask)][RKey{a, s, sp, o}] = RVal{v, seq_};
  }

  void reward(const Token& tag) {
    begin_entries(tag);
    expect_colon(tag);
    ++seq_;
    const int S = states_.size(), Z = observations_.size();
    const Token at = lex_.next();
    const int a = resolve(at, actions_, "action");
    expect_colon(at);
    const Token st = lex_.next();
    const int s = resolve(st, states_, "state");
    if (lex_.peek().kind == Tok::Colon) {
      lex_.next();
      const Token spt = lex_.next();
      const int sp = resolve(spt, states_, "state");
      if (lex_.peek().kind == Tok::Colon) {
        lex_.next();
        const int o = resolve(lex_.next(), observations_, "observation");
        const Token v = expect_number("a reward value");
        no_more_numbers([&] { return fmt::format("unexpected number '{}' after the reward value", lex_.peek().text); });
        add_rule(a, s, sp, o, v.number);
        return;
      }
      read_row(Z, false, buf_);
      for (int o = 0; o < Z; ++o) add_rule(a, s, sp, o, buf_[static_cast<std::size_t>(o)]);
      return;
    }
    for (int sp = 0; sp < S; ++sp) {
      read_matrix_row(sp, S, Z, false, buf_);
      for (int o = 0; o < Z; ++o) add_rule(a, s, sp, o, buf_[static_cast<std::size_t>(o)]);
    }
  }

  /// R(s,a) = Σ_{s',o} T(s,a,s') O(s',a,o) R(a,s,s',o), where R(a,s,s',o) is the value of the
  /// latest rule matching it (0 if none). When no rule depends on s' (or on o) the inner sums are
  /// skipped: the rows sum to 1, so the value is taken as is.
  Eigen::MatrixXd reduce_rewards() {
    const int S = states_.size(), A = actions_.size();
    std::vector<int> p0, p1, p2, p3;  // masks by dependence: none, on s', on o, on both
    for (int m = 0; m < 16; ++m) {
      if (rules_[static_cast<std::size_t>(m)].empty()) continue;
      const bool wsp = m & kWildSp, wo = m & kWildO;
      (wsp && wo ? p0 : !wsp && wo ? p1 : wsp ? p2 : p3).push_back(m);
    }
    auto best_of = [&](RVal best, const std::vector<int>& masks, int a, int s, int sp, int o) {
      for (int m : masks) {
        const RKey key{m & kWildA ? -1 : a, m & kWildS ? -1 : s, m & kWildSp ? -1 : sp, m & kWildO ? -1 : o};
        const auto& map = rules_[static_cast<std::size_t>(m)];
        const auto it = map.find(key);
        if (it != map.end() && it->second.seq > best.seq) best = it->second;
      }
      return best;
    };
    Eigen::MatrixXd R = Eigen::MatrixXd::Zero(S, A);
    for (int a = 0; a < A; ++a)
      for (int s = 0; s < S; ++s) {
        const RVal b0 = best_of(RVal{}, p0, a, s, -1, -1);
        if (p1.empty() && p2.empty() && p3.empty()) {
          R(s, a) = b0.value;
          continue;
        }
        double total = 0.0;
        for (const auto& [sp, t] : trans_.row(a, s).e) {
          const RVal b1 = best_of(b0, p1, a, s, sp, -1);
          if (p2.empty() && p3.empty()) {
            total += t * b1.value;
            continue;
          }
          double inner = 0.0;
          for (const auto& [o, q] : obs_.row(a, sp).e)
            inner += q * best_of(best_of(b1, p2, a, s, -1, o), p3, a, s, sp, o).value;
          total += t * inner;
        }
        R(s, a) = total;
      }
    return cost_ ? Eigen::MatrixXd(-R) : R;
  }

  // --- end of file -----------------------------------------------------------------------------

  void normalise(Table& t, const char* what) {
    const Token eof = lex_.peek();
    for (int a = 0; a < t.actions; ++a)
      for (int r = 0; r < t.rows; ++r) {
        Row& row = t.row(a, r);
        if (row.line == 0)
          lex_.fail(eof, fmt::format("no {} probabilities are given for state '{}' under action '{}'", what,
                                     states_.name(r), actions_.name(a)));
        double sum = 0.0;
        for (const auto& e : row.e) sum += e.second;
        if (std::abs(sum - 1.0) > kSumTolerance)
          lex_.fail(row.line, row.col,
                    fmt::format("{} row for state '{}' under action '{}' sums to {:.10g}, not 1", what, states_.name(r),
                                actions_.name(a), sum));
        if (std::abs(sum - 1.0) > kExactTolerance)
          for (auto& e : row.e) e.second /= sum;
      }
  }

  static Eigen::SparseMatrix<double, Eigen::RowMajor> build(Table& t, int a) {
    Eigen::SparseMatrix<double, Eigen::RowMajor> m(t.rows, t.cols);
    std::size_t nnz = 0;
    for (int r = 0; r < t.rows; ++r) nnz += t.row(a, r).e.size();
    m.reserve(static_cast<Eigen::Index>(nnz));
    for (int r = 0; r < t.rows; ++r) {
      m.startVec(r);
      for (const auto& [c, v] : t.row(a, r).e) m.insertBack(r, c) = v;
    }
    m.finalize();
    return m;
  }

  Pomdp finish() {
    const Token eof = lex_.peek();
    if (!discount_) lex_.fail(eof, "the file has no 'discount:' declaration");
    if (!states_.declared) lex_.fail(eof, "the file has no 'states:' declaration");
    if (!actions_.declared) lex_.fail(eof, "the file has no 'actions:' declaration");
    if (!observations_.declared) lex_.fail(eof, "the file has no 'observations:' declaration");
    if (!entries_started_) lex_.fail(eof, "no transition probabilities are given (the file has no T: entries)");
    normalise(trans_, "transition");
    normalise(obs_, "observation");

    Pomdp p;
    p.discount = *discount_;
    p.R = reduce_rewards();
    const int A = actions_.size();
    p.T.reserve(static_cast<std::size_t>(A));
    p.O.reserve(static_cast<std::size_t>(A));
    for (int a = 0; a < A; ++a) {
      p.T.push_back(build(trans_, a));
      p.O.emplace_back(build(obs_, a));
    }
    p.start = std::move(*start_);
    p.state_names = states_.take_names();
    p.action_names = actions_.take_names();
    p.observation_names = observations_.take_names();
    p.validate();
    return p;
  }

  Lexer lex_;
  std::optional<double> discount_;
  bool values_seen_ = false;
  bool cost_ = false;
  Names states_, actions_, observations_;
  std::optional<Token> start_token_;
  std::optional<Eigen::VectorXd> start_;
  bool entries_started_ = false;
  Table trans_, obs_;
  std::size_t nonzeros_ = 0;
  std::array<RuleMap, 16> rules_;
  std::uint64_t seq_ = 0;
  std::vector<double> buf_;
};

}  // namespace

Pomdp read_cassandra(std::string_view text, const std::string& name) { return Reader(text::without_bom(text), name).run(); }

Pomdp read_cassandra_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw UsageError(fmt::format("'{}' is a directory, not a file", path));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError(fmt::format("cannot open '{}'", path));
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw UsageError(fmt::format("cannot read '{}'", path));
  return read_cassandra(buf.str(), path);
}

}  // namespace ppi
