// Malformed .POMDP input: every error is an InputError at the offending token.
#include <catch2/catch.hpp>

#include <sstream>
#include <string>
#include <vector>

#include "runtime/diagnostic.hpp"
#include "stdlib/cassandra.hpp"

using namespace ppi;

namespace {

// A valid tiger problem, one statement per line (line numbers matter below).
const std::vector<std::string> kTiger = {
    "discount: 0.95",                        // 1
    "values: reward",                        // 2
    "states: tiger-left tiger-right",        // 3
    "actions: listen open-left open-right",  // 4
    "observations: tiger-left tiger-right",  // 5
    "T: listen identity",                    // 6
    "T: open-left uniform",                  // 7
    "T: open-right uniform",                 // 8
    "O: listen 0.85 0.15 0.15 0.85",         // 9
    "O: open-left uniform",                  // 10
    "O: open-right uniform",                 // 11
    "R: listen : * : * : * -1",              // 12
};

std::string join(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

/// The tiger text with line `line` (1-based) replaced; "" with erase = true drops it.
std::string tiger_with(int line, const std::string& replacement, bool erase = false) {
  std::vector<std::string> lines = kTiger;
  if (erase)
    lines.erase(lines.begin() + (line - 1));
  else
    lines[static_cast<std::size_t>(line - 1)] = replacement;
  return join(lines);
}

InputError error_of(const std::string& text) {
  try {
    read_cassandra(text, "bad.POMDP");
  } catch (const InputError& e) {
    return e;
  }
  FAIL("no InputError for:\n" << text);
  throw;  // unreachable
}

void check_error(const std::string& text, int line, int col, const std::string& message) {
  INFO(text);
  const InputError e = error_of(text);
  INFO(e.what());
  CHECK(e.pos().file == "bad.POMDP");
  CHECK(e.pos().line == line);
  CHECK(e.pos().col == col);
  CHECK_THAT(e.message(), Catch::Contains(message));
}

}  // namespace

TEST_CASE("the unmodified error-test base text is valid", "[cassandra]") {
  CHECK_NOTHROW(read_cassandra(join(kTiger), "ok.POMDP"));
}

TEST_CASE("a leading UTF-8 byte-order mark is accepted, a second one or another control byte is not", "[cassandra]") {
  const std::string bom = "\xEF\xBB\xBF";
  CHECK(to_cassandra(read_cassandra(bom + join(kTiger), "bom.POMDP")) == to_cassandra(read_cassandra(join(kTiger), "ok.POMDP")));
  check_error(bom + bom + join(kTiger), 1, 1, "unexpected token");
  check_error(bom + "\x01" + join(kTiger), 1, 1, "unexpected control character (byte 0x01)");
  check_error(bom, 1, 1, "file is empty");
}

TEST_CASE("error: empty file", "[cassandra]") {
  check_error("", 1, 1, "file is empty");
  check_error("  # only a comment\n\n\t\n", 1, 1, "file is empty");
}

TEST_CASE("error: truncated matrix", "[cassandra]") {
  check_error(tiger_with(9, "O: listen 0.85 0.15 0.15"), 10, 1, "matrix ends early: expected 4 numbers, found 3");
  // At the end of the file the caret sits just after the last number.
  check_error(join({kTiger[0], kTiger[1], kTiger[2], kTiger[3], kTiger[4], "O: listen", "0.85 0.15", "0.15"}), 8, 5,
              "matrix ends early: expected 4 numbers, found 3");
  check_error(tiger_with(6, "T: listen 1 0 0"), 7, 1, "matrix ends early: expected 4 numbers, found 3");
  check_error(tiger_with(12, "R: listen : tiger-left 1 2 3"), 12, 29, "matrix ends early: expected 4 numbers, found 3");
}

TEST_CASE("error: row not summing to 1 points at the tag that last set the row", "[cassandra]") {
  check_error(tiger_with(9, "O: listen 0.85 0.05 0.15 0.85"), 9, 1,
              "observation row for state 'tiger-left' under action 'listen' sums to 0.9, not 1");
  // The identity row is overridden later on the same line: the second T is blamed.
  check_error(tiger_with(6, "T: listen identity T: listen : tiger-left : tiger-right 0.5"), 6, 20,
              "transition row for state 'tiger-left' under action 'listen' sums to 1.5, not 1");
  check_error(tiger_with(6, "T: listen : * 0.5 0.5\nT: listen : tiger-right : tiger-right 0.6"), 7, 1,
              "row for state 'tiger-right' under action 'listen' sums to 1.1, not 1");
  // A row nobody wrote: reported at the end of the file.
  check_error(tiger_with(11, "", true), 11, 25,
              "no observation probabilities are given for state 'tiger-left' under action 'open-right'");
}

TEST_CASE("error: unknown names", "[cassandra]") {
  check_error(tiger_with(6, "T: listen : tiger-middle : tiger-left 1.0"), 6, 13, "unknown state name 'tiger-middle'");
  check_error(tiger_with(6, "T: look identity"), 6, 4, "unknown action name 'look'");
  check_error(tiger_with(9, "O: listen : tiger-left : roar 1"), 9, 26, "unknown observation name 'roar'");
  check_error(tiger_with(12, "R: listen : * : * : roar -1"), 12, 21, "unknown observation name 'roar'");
  check_error(tiger_with(12, "R: listen : * : * : : -1"), 12, 21, "expected an observation name or index, found ':'");
}

TEST_CASE("error: wrong count of names", "[cassandra]") {
  check_error(tiger_with(3, "states: 3 a b"), 3, 9, "'states:' declares 3 states but lists 2 names");
  check_error(tiger_with(4, "actions: 1 a b"), 4, 10, "'actions:' declares 1 action but lists 2 names");
  check_error(tiger_with(3, "states: a a"), 3, 11, "duplicate state name 'a'");
  check_error(tiger_with(3, "states: tiger-left uniform"), 3, 20, "'uniform' is a reserved word");
  check_error(tiger_with(3, "states:"), 4, 1, "expected a count or a list of names after 'states:', found 'actions'");
  check_error(tiger_with(3, "states: 2.5"), 3, 9, "state count '2.5' is not a whole number");
  check_error(tiger_with(3, "states: 0"), 3, 9, "state count must be at least 1");
}

TEST_CASE("error: garbage token", "[cassandra]") {
  check_error(tiger_with(7, "T: open-left uniform blah"), 7, 22, "unexpected token 'blah'");
  check_error(tiger_with(1, "blah: 0.95"), 1, 1, "unexpected token 'blah'");
  check_error(tiger_with(7, "T: open-left\x01 uniform"), 7, 13, "unexpected control character (byte 0x01)");
  check_error(tiger_with(9, "O: listen 0.85 0.15 0.15 0.85 0.5"), 9, 31, "too many numbers: expected 4 in this matrix");
  check_error(tiger_with(6, "T: listen : tiger-left : tiger-left 1 0"), 6, 39,
              "unexpected number '0' after the probability");
  check_error(tiger_with(9, "O: listen 0.85 0.15 1.2.3 0.85"), 9, 21, "'1.2.3' is not a number");
  check_error(tiger_with(9, "O: open-left identity"), 9, 14, "'identity' is only allowed for a transition matrix");
  check_error(tiger_with(10, "O: open-left : tiger-left reset"), 10, 27,
              "'reset' is only allowed for a transition row");
  check_error(tiger_with(2, "values: profit"), 2, 9, "expected 'reward' or 'cost' after 'values:', found 'profit'");
}

TEST_CASE("error: negative probability", "[cassandra]") {
  check_error(tiger_with(6, "T: listen : tiger-left : tiger-left -0.1"), 6, 37, "probability -0.1 is negative");
  check_error(tiger_with(9, "O: listen 0.85 0.15 -0.15 1.15"), 9, 21, "probability -0.15 is negative");
  check_error(tiger_with(6, "T: listen : tiger-left : tiger-left 2"), 6, 37, "probability 2 is greater than 1");
}

TEST_CASE("error: discount outside the unit interval", "[cassandra]") {
  check_error(tiger_with(1, "discount: 1.5"), 1, 11, "discount 1.5 is outside [0, 1]");
  check_error(tiger_with(1, "discount: -0.5"), 1, 11, "discount -0.5 is outside [0, 1]");
  check_error(tiger_with(1, "discount: nan"), 1, 11, "'nan' is not a finite number");
  check_error(tiger_with(1, "# no discount"), 12, 25, "the file has no 'discount:' declaration");
}

TEST_CASE("error: missing colon", "[cassandra]") {
  check_error(tiger_with(6, "T listen identity"), 6, 3, "expected ':' after 'T'");
  check_error(tiger_with(3, "states tiger-left tiger-right"), 3, 8, "expected ':' after 'states'");
  check_error(tiger_with(12, "R: listen -1"), 12, 11, "expected ':' after 'listen'");
}

TEST_CASE("error: too few numbers in a row", "[cassandra]") {
  check_error(tiger_with(9, "O: listen : tiger-left 0.85"), 10, 1, "expected 2 numbers in this row, found 1");
  check_error(tiger_with(6, "T: listen : tiger-left 1 blah"), 6, 26, "expected 2 numbers in this row, found 1");
  check_error(tiger_with(12, "R: listen : * : *"), 12, 18, "expected 2 numbers in this row, found 0");
  check_error(tiger_with(5, "observations: tiger-left tiger-right\nstart: 0.5"), 7, 1,
              "expected 2 numbers in the start distribution, found 1");
}

TEST_CASE("error: NaN and infinities", "[cassandra]") {
  check_error(tiger_with(9, "O: listen nan 0.15 0.15 0.85"), 9, 11, "'nan' is not a finite number");
  check_error(tiger_with(9, "O: listen 0.85 inf 0.15 0.85"), 9, 16, "'inf' is not a finite number");
  check_error(tiger_with(12, "R: listen : * : * : * -Infinity"), 12, 23, "'-Infinity' is not a finite number");
  check_error(tiger_with(12, "R: listen : * : * : * 1e999"), 12, 23, "number '1e999' is too large");
}

TEST_CASE("error: out-of-range index", "[cassandra]") {
  check_error(tiger_with(6, "T: listen : 2 : 0 1.0"), 6, 13,
              "state index 2 is out of range (the problem has 2 states)");
  check_error(tiger_with(6, "T: 3 identity"), 6, 4, "action index 3 is out of range (the problem has 3 actions)");
  check_error(tiger_with(6, "T: -1 identity"), 6, 4, "action index -1 is out of range");
  check_error(tiger_with(9, "O: 0 : 0 : 99999999999999999999 1"), 9, 12,
              "observation index 99999999999999999999 is out");
}

TEST_CASE("error: huge counts are refused before anything is allocated", "[cassandra]") {
  check_error(tiger_with(3, "states: 999999999999"), 3, 9,
              "state count 999999999999 is too large (the limit is 10000000)");
  check_error(tiger_with(3, "states: 99999999999999999999999"), 3, 9, "is too large");
  check_error(tiger_with(5, "observations: 10000001"), 5, 15, "observation count 10000001 is too large");
  check_error(tiger_with(3, "states: 10000000"), 4, 1,
              "10000000 states and 3 actions make 30000000 state-action pairs, more than the limit of 16777216");
}

TEST_CASE("error: declarations out of order or repeated", "[cassandra]") {
  check_error(tiger_with(5, "T: listen identity"), 5, 1, "'T:' entry comes before the 'observations:' declaration");
  check_error(tiger_with(12, "start: uniform"), 12, 1, "'start' must come before the first T:, O: or R: entry");
  check_error(tiger_with(12, "states: 2"), 12, 1, "'states:' must come before the first T:, O: or R: entry");
  check_error(tiger_with(2, "discount: 0.9"), 2, 1, "'discount:' is given twice");
  check_error(tiger_with(3, "start: uniform"), 3, 1, "'start' comes before the 'states:' declaration");
}

TEST_CASE("error: bad start distributions", "[cassandra]") {
  const auto with_start = [](const std::string& start) {
    return tiger_with(5, "observations: tiger-left tiger-right\n" + start);
  };
  check_error(with_start("start: 0.5 0.6"), 6, 1, "start distribution sums to 1.1, not 1");
  check_error(with_start("start exclude: tiger-left tiger-right"), 6, 1, "'start exclude:' excludes every state");
  check_error(with_start("start include: *"), 6, 16, "a wildcard '*' is not allowed here");
  check_error(with_start("start include:"), 7, 1, "expected a state after 'start include:', found 'T'");
  check_error(with_start("start: 5"), 6, 8, "state index 5 is out of range");
  check_error(with_start("start: tiger-middle"), 6, 8, "unknown state name 'tiger-middle'");
  check_error(with_start("start include tiger-left"), 6, 15, "expected ':' after 'include'");
  check_error(with_start("start = uniform"), 6, 7, "expected ':', 'include' or 'exclude' after 'start'");
}

TEST_CASE("error what() is rendered with the source line and a caret", "[cassandra]") {
  const InputError e = error_of(tiger_with(3, "states: 999999999999"));
  CHECK(std::string(e.what()) ==
        "bad.POMDP:3:9: error: state count 999999999999 is too large (the limit is 10000000)\n"
        "  states: 999999999999\n"
        "          ^");
  const InputError tab = error_of(tiger_with(6, "T:\tlisten : tiger-middle : tiger-left 1.0"));
  CHECK_THAT(tab.what(), Catch::EndsWith("\n  T:\tlisten : tiger-middle : tiger-left 1.0\n    \t         ^"));
  // CRLF files: the '\r' is not part of the shown line.
  std::string crlf;
  for (char ch : tiger_with(6, "T: listen : tiger-middle : tiger-left 1.0")) {
    if (ch == '\n') crlf += '\r';
    crlf += ch;
  }
  const InputError c = error_of(crlf);
  CHECK(c.pos().line == 6);
  CHECK(c.pos().col == 13);
  CHECK_THAT(c.what(), Catch::Contains("\n  T: listen : tiger-middle : tiger-left 1.0\n              ^"));
}

TEST_CASE("no input crashes or hangs the reader: truncations and byte flips", "[cassandra]") {
  const std::string base = tiger_with(6, "T: listen : * : * 0 T: listen : tiger-left\n1 0 T: listen : 1 reset") +
                           "R: open-left : tiger-left : tiger-left\n-100 -100\nR: * : * 5 5 5 5\n";
  REQUIRE_NOTHROW(read_cassandra(base, "ok"));
  int errors = 0, parsed = 0;
  auto attempt = [&](const std::string& text) {
    try {
      read_cassandra(text, "fuzz");
      ++parsed;
    } catch (const InputError&) {
      ++errors;
    }
  };
  for (std::size_t n = 0; n < base.size(); ++n) attempt(base.substr(0, n));
  const std::string bytes = std::string(":*#-+.e0 \n\x01\xff") + std::string(1, '\0') + "9aT";
  for (std::size_t i = 0; i < base.size(); ++i)
    for (char b : bytes) {
      std::string t = base;
      t[i] = b;
      attempt(t);
    }
  CHECK(errors > 0);
  CHECK(parsed > 0);
}
