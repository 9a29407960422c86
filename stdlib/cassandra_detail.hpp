#pragma once
// Internal to the Cassandra reader and writer (stdlib/cassandra_reader.cpp, cassandra_writer.cpp):
// the lexical rules both sides must agree on so that a written file always reads back.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace ppi::cassandra_detail {

/// Largest count accepted for `states:`, `actions:` or `observations:`.
inline constexpr long long kMaxCount = 10'000'000;
/// Largest number of state-action pairs (S·A); the reader keeps one row per pair for T and O.
inline constexpr long long kMaxStateActions = 1LL << 24;
/// Largest number of observation-action pairs (Z·A).
inline constexpr long long kMaxObservationActions = 1LL << 24;
/// Largest number of nonzero probabilities held in T and O together while reading.
inline constexpr std::size_t kMaxNonzeros = std::size_t{1} << 25;
/// Rows (and the start vector) whose sum is within this of 1 are accepted and renormalised.
inline constexpr double kSumTolerance = 1e-5;
/// Rows within this of 1 are kept exactly as written (no division), so a written file reads back
/// bit for bit; it equals Pomdp::validate's default tolerance.
inline constexpr double kExactTolerance = 1e-9;

/// Bytes that end a word: whitespace, ':', '*' and '#'.
inline bool is_separator(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v' || c == ':' || c == '*' || c == '#';
}

/// [+-]? (digits [. digits*] | . digits) ([eE] [+-]? digits)?  — every usual number form.
/// `integer` is set when the text is [+-]? digits only.
inline bool is_number_text(std::string_view s, bool* integer = nullptr) {
  std::size_t i = 0, n = s.size();
  if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
  std::size_t int_digits = 0, frac_digits = 0;
  while (i < n && s[i] >= '0' && s[i] <= '9') ++i, ++int_digits;
  bool dot = false;
  if (i < n && s[i] == '.') {
    dot = true;
    ++i;
    while (i < n && s[i] >= '0' && s[i] <= '9') ++i, ++frac_digits;
  }
  if (int_digits + frac_digits == 0) return false;
  bool exponent = false;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    exponent = true;
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    std::size_t exp_digits = 0;
    while (i < n && s[i] >= '0' && s[i] <= '9') ++i, ++exp_digits;
    if (exp_digits == 0) return false;
  }
  if (i != n) return false;
  if (integer) *integer = !dot && !exponent;
  return true;
}

/// Words with a fixed meaning; none of them can name a state, action or observation.
inline bool is_reserved_word(std::string_view w) {
  static constexpr std::string_view kReserved[] = {"discount", "values",  "states",  "actions",  "observations", "T",
                                                   "O",        "R",       "uniform", "identity", "reward",       "cost",
                                                   "start",    "include", "exclude", "reset"};
  for (std::string_view r : kReserved)
    if (w == r) return true;
  return false;
}

/// A name is a word (no whitespace, ':', '*', '#' or control character) that is not reserved and
/// does not begin like a number (a digit, '+', '-' or '.').
inline bool is_valid_name(std::string_view w) {
  if (w.empty() || is_reserved_word(w)) return false;
  const char c0 = w.front();
  if ((c0 >= '0' && c0 <= '9') || c0 == '+' || c0 == '-' || c0 == '.') return false;
  for (char c : w) {
    const auto u = static_cast<unsigned char>(c);
    if (is_separator(c) || u < 0x20 || u == 0x7f) return false;
  }
  return true;
}

/// True when names are exactly "0", "1", ..., i.e. what a count-only declaration produces.
inline bool is_plain_numbering(const std::vector<std::string>& names) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] != std::to_string(i)) return false;
  return true;
}

}  // namespace ppi::cassandra_detail
