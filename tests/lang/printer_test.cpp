#include <catch2/catch.hpp>

#include "lang_helpers.hpp"

using namespace lang_test;

namespace {

std::string reformat_expr(const std::string& text) {
  SourceManager sm;
  std::vector<Diagnostic> ds;
  const auto e = parse_expression(sm, sm.add_file("e", text), ds);
  REQUIRE(e);
  return format_expr(*e);
}

std::string reformat(const std::string& text) {
  SourceManager sm;
  sm.set_disk_access(false);
  const ParseResult r = parse(sm, sm.add_file("s.ppl", text), ParseOptions{50, false});
  REQUIRE(r.ok());
  return format_spec(r.spec);
}

}  // namespace

TEST_CASE("expressions print with the parentheses they need and no more", "[lang][printer]") {
  CHECK(reformat_expr("1+2*3") == "1 + 2 * 3");
  CHECK(reformat_expr("(1+2)*3") == "(1 + 2) * 3");
  CHECK(reformat_expr("1-(2-3)") == "1 - (2 - 3)");
  CHECK(reformat_expr("(1-2)-3") == "1 - 2 - 3");
  CHECK(reformat_expr("8/(4/2)") == "8 / (4 / 2)");
  CHECK(reformat_expr("2^(3^2)") == "2 ^ 3 ^ 2");
  CHECK(reformat_expr("(2^3)^2") == "(2 ^ 3) ^ 2");
  CHECK(reformat_expr("(-2)^2") == "(-2) ^ 2");
  CHECK(reformat_expr("-(2^2)") == "-2 ^ 2");
  CHECK(reformat_expr("-(1+2)") == "-(1 + 2)");
  CHECK(reformat_expr("- -1") == "-(-1)");
  CHECK(reformat_expr("2^-1") == "2 ^ -1");
  CHECK(reformat_expr("a*-b") == "a * -b");
  CHECK(reformat_expr("(a)") == "a");
  CHECK(reformat_expr("f( 1 ,x=2 , p~g( ) )") == "f(1, x = 2, p ~ g())");
  CHECK(reformat_expr(".5e+1") == ".5e+1");  // numbers keep their spelling
  CHECK(reformat_expr(R"("q\"\\")") == R"("q\"\\")");
}

TEST_CASE("specs print in one canonical layout", "[lang][printer]") {
  CHECK(reformat("environment   t=tiger ;infer joint{burnin=500;samples~poisson(50);}plan pbvi,bpi(iterations=1);") ==
        "environment t = tiger;\n"
        "infer joint {\n"
        "  burnin = 500;\n"
        "  samples ~ poisson(50);\n"
        "}\n"
        "plan pbvi, bpi(iterations = 1);\n");
  CHECK(reformat("couple f ( pi|M ) = delta_plan ( ) ;") == "couple f(pi | M) = delta_plan();\n");
  CHECK(reformat("experiment{};infer em{}") == "experiment {}\ninfer em {}\n");
  CHECK(reformat("include \"a b.ppl\" ;") == "include \"a b.ppl\";\n");
  CHECK(reformat("// only comments\n").empty());
}

TEST_CASE("the tree printer shows every node with its span", "[lang][printer]") {
  SourceManager sm;
  const ParseResult r = parse(sm, sm.add_file("t.ppl", "schedule a = -x ^ 2;"));
  REQUIRE(r.ok());
  CHECK(print_tree(r.spec, sm) ==
        "spec \"t.ppl\"\n"
        "  schedule @1:1-1:21\n"
        "    name a @1:10-1:11\n"
        "    negate @1:14-1:20\n"
        "      binary ^ @1:15-1:20\n"
        "        call x @1:15-1:16\n"
        "        number 2 @1:19-1:20\n");
  CHECK(print_tree(r.spec, sm, TreeOptions{false}) ==
        "spec \"t.ppl\"\n"
        "  schedule\n"
        "    name a\n"
        "    negate\n"
        "      binary ^\n"
        "        call x\n"
        "        number 2\n");
}
