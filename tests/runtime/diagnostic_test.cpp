#include <catch2/catch.hpp>

#include "runtime/diagnostic.hpp"

using namespace ppi;

TEST_CASE("diagnostics render clang-style with a caret under the column", "[diagnostic]") {
  const std::string text = "discount: 0.95\nstates: 2\nT: listen x\n";
  InputError e({"tiger.POMDP", 3, 11}, "unknown state name 'x'", source_line_of(text, 3));
  CHECK(std::string(e.what()) == "tiger.POMDP:3:11: error: unknown state name 'x'\n  T: listen x\n            ^");
  CHECK(e.pos().line == 3);
  CHECK(e.message() == "unknown state name 'x'");
}

TEST_CASE("source_line_of handles edges", "[diagnostic]") {
  CHECK(source_line_of("a\r\nb", 1) == "a");
  CHECK(source_line_of("a\nb", 2) == "b");
  CHECK(source_line_of("a\nb", 3).empty());
  CHECK(source_line_of("a", 0).empty());
}

TEST_CASE("a caret past the end of the line still points after it", "[diagnostic]") {
  const std::string s = render_diagnostic({"f", 1, 4}, "error", "unexpected end of file", "ab");
  CHECK(s == "f:1:4: error: unexpected end of file\n  ab\n     ^");
}
