#include <catch2/catch.hpp>

#include <cstdint>
#include <random>

#include <fmt/format.h>

#include "lang/diagnostics.hpp"
#include "lang_helpers.hpp"

using namespace lang_test;

namespace {

/// Parses `text` as an in-memory spec named "test.ppl".
struct Parsed {
  SourceManager sm;
  ParseResult result;
  explicit Parsed(const std::string& text, ParseOptions options = {}) {
    sm.set_disk_access(false);
    result = parse(sm, sm.add_file("test.ppl", text), options);
  }
  std::string errors() const { return render(sm, result.diagnostics); }
  const ast::Statement& statement(std::size_t i) const { return result.spec.statements.at(i); }
};

/// The expression of `text`, as an s-expression; "error: ..." when it does not parse.
std::string expr(const std::string& text) {
  SourceManager sm;
  std::vector<Diagnostic> ds;
  const auto e = parse_expression(sm, sm.add_file("expr", text), ds);
  if (!e) return "error: " + (ds.empty() ? std::string("?") : ds.front().message);
  return sexpr(*e);
}

const ast::Number& number(const std::string& text) {
  static std::vector<std::unique_ptr<ast::Expr>> keep;
  SourceManager sm;
  std::vector<Diagnostic> ds;
  auto e = parse_expression(sm, sm.add_file("n", text), ds);
  REQUIRE(e);
  keep.push_back(std::make_unique<ast::Expr>(std::move(*e)));
  const auto* n = keep.back()->as<ast::Number>();
  REQUIRE(n);
  return *n;
}

}  // namespace

TEST_CASE("numbers are read in every usual form", "[lang][parser]") {
  CHECK(number("42").value == 42);
  CHECK(number("42").is_integer());
  CHECK(number("007").value == 7);
  CHECK(number("3.25").value == 3.25);
  CHECK_FALSE(number("3.25").is_integer());
  CHECK(number("5.").value == 5);
  CHECK_FALSE(number("5.").is_integer());
  CHECK(number(".5").value == 0.5);
  CHECK(number("1e3").value == 1000);
  CHECK_FALSE(number("1e3").is_integer());
  CHECK(number("2E10").value == 2e10);
  CHECK(number("2.5e-4").value == 2.5e-4);
  CHECK(number(".1E+2").value == Approx(10));
  CHECK(number("  12  ").text == "12");
  CHECK(expr("1e") == "error: malformed number '1e'");
  CHECK(expr("1e+") == "error: malformed number '1e'");
  CHECK(expr("10k") == "error: malformed number '10k'");
  CHECK(expr("1.2.3") == "error: malformed number '1.2.3'");
  CHECK(expr("1e999") == "error: number '1e999' is out of range");
  CHECK(expr(".") == "error: expected an expression, found '.'");
}

TEST_CASE("operators have the usual precedence and associativity", "[lang][parser]") {
  CHECK(expr("1 + 2 * 3") == "(+ 1 (* 2 3))");
  CHECK(expr("(1 + 2) * 3") == "(* (+ 1 2) 3)");
  CHECK(expr("1 - 2 - 3") == "(- (- 1 2) 3)");
  CHECK(expr("8 / 4 / 2") == "(/ (/ 8 4) 2)");
  CHECK(expr("2 ^ 3 ^ 2") == "(^ 2 (^ 3 2))");
  CHECK(expr("-2 ^ 2") == "(neg (^ 2 2))");
  CHECK(expr("(-2) ^ 2") == "(^ (neg 2) 2)");
  CHECK(expr("2 ^ -1") == "(^ 2 (neg 1))");
  CHECK(expr("-a * b") == "(* (neg a) b)");
  CHECK(expr("3 * -x") == "(* 3 (neg x))");
  CHECK(expr("1 - -1") == "(- 1 (neg 1))");
  CHECK(expr("- - 1") == "(neg (neg 1))");
  CHECK(expr("0.5 * n / N") == "(/ (* 0.5 n) N)");
  CHECK(expr("1-1") == "(- 1 1)");
  CHECK(expr("((((7))))") == "7");
  CHECK(expr("f(1, x = 2, p ~ g(3))") == "f(1,x=2,p~g(3))");
  CHECK(expr("f()") == "f()");
  CHECK(expr("f") == "f");
  CHECK(expr("f(g(h(1)))") == "f(g(h(1)))");
  CHECK(expr("geometric(from = 0.1, to = 10 * 2)") == "geometric(from=0.1,to=(* 10 2))");
}

TEST_CASE("parse_expression rejects what is not exactly one expression", "[lang][parser]") {
  CHECK(expr("") == "error: expected an expression");
  CHECK(expr("   // only a comment") == "error: expected an expression");
  CHECK(expr("1 2") == "error: unexpected '2' after the expression");
  CHECK(expr("1 +") == "error: expected an expression after '+'");
  CHECK(expr("f(a = 1, 2)") == "error: positional argument after a named argument");
  CHECK(expr("+1") == "error: expected an expression, found '+'");
  CHECK(expr("1 /* open") == "error: unterminated comment");
}

TEST_CASE("strings decode their escapes", "[lang][parser]") {
  SourceManager sm;
  std::vector<Diagnostic> ds;
  const auto e = parse_expression(sm, sm.add_file("s", R"("a \"b\" \\ \n\t\r end")"), ds);
  REQUIRE(e);
  REQUIRE(e->as<ast::String>());
  CHECK(e->as<ast::String>()->value == "a \"b\" \\ \n\t\r end");
  CHECK(quote_string(e->as<ast::String>()->value) == R"("a \"b\" \\ \n\t\r end")");
  CHECK(expr(R"("\q")") == "error: unknown escape sequence '\\q' in string");
  CHECK(expr("\"abc") == "error: unterminated string");
  CHECK(expr("\"abc\ndef\"") == "error: unterminated string");
}

TEST_CASE("statements carry their parts and spans", "[lang][parser]") {
  Parsed p(
      "environment t = rocksample(n = 4, k = 4);\n"
      "couple f(pi | M) = exp_value(scale = a);\n"
      "infer joint { burnin = 500; samples ~ poisson(50); }\n"
      "plan pbvi, bpi(iterations = 1);\n");
  INFO(p.errors());
  REQUIRE(p.result.ok());
  REQUIRE(p.result.spec.statements.size() == 4);

  const auto* env = p.statement(0).as<ast::EnvironmentDecl>();
  REQUIRE(env);
  CHECK(p.statement(0).keyword() == "environment");
  CHECK(env->name.name == "t");
  const auto* call = env->value.as<ast::Call>();
  REQUIRE(call);
  CHECK(call->has_parens);
  CHECK(call->positional_count() == 0);
  REQUIRE(call->find("k"));
  CHECK(sexpr(call->find("k")->value) == "4");
  CHECK(call->find("m") == nullptr);
  CHECK(p.sm.slice(env->span) == "environment t = rocksample(n = 4, k = 4);");
  CHECK(p.sm.slice(call->span) == "rocksample(n = 4, k = 4)");
  CHECK(p.sm.position(call->span).col == 17);

  const auto* couple = p.statement(1).as<ast::CoupleDecl>();
  REQUIRE(couple);
  CHECK(couple->name.name == "f");
  CHECK(couple->policy.name == "pi");
  CHECK(couple->world.name == "M");
  CHECK(sexpr(couple->value) == "exp_value(scale=a)");

  const auto* infer = p.statement(2).as<ast::InferDecl>();
  REQUIRE(infer);
  CHECK(infer->approach.name == "joint");
  REQUIRE(infer->block);
  REQUIRE(infer->block->settings.size() == 2);
  CHECK(infer->block->find("samples")->kind == ast::ArgKind::prior);
  CHECK(p.sm.slice(infer->block->span) == "{ burnin = 500; samples ~ poisson(50); }");
  CHECK(p.sm.slice(p.statement(2).span()) == "infer joint { burnin = 500; samples ~ poisson(50); }");

  const auto* plan = p.statement(3).as<ast::PlanDecl>();
  REQUIRE(plan);
  REQUIRE(plan->planners.size() == 2);
  CHECK_FALSE(plan->planners[0].has_parens);
  CHECK(plan->planners[1].callee.name == "bpi");
}

TEST_CASE("a bare name is a call without parentheses", "[lang][parser]") {
  Parsed p("policy pi ~ uniform;\nschedule s = a;\n");
  REQUIRE(p.result.ok());
  const auto* pol = p.statement(0).as<ast::PolicyDecl>();
  REQUIRE(pol);
  CHECK(pol->prior.callee.name == "uniform");
  CHECK_FALSE(pol->prior.has_parens);
  CHECK(pol->prior.args.empty());
}

TEST_CASE("every syntax error of a file is reported in one run", "[lang][parser]") {
  Parsed p(
      "enviroment t = tiger;\n"
      "world M ~ ipomdp(\n"
      "infer joint { burnin = ; samples = 50; thin = ; }\n"
      "plan pbvi;\n"
      "experiment { trials 10; }\n");
  INFO(p.errors());
  REQUIRE(p.result.diagnostics.size() == 5);
  CHECK(p.result.diagnostics[0].message == "unknown statement keyword 'enviroment'; did you mean 'environment'?");
  CHECK(p.result.diagnostics[1].message == "expected an argument or ')'");
  CHECK(p.sm.position(p.result.diagnostics[1].span).line == 2);  // just after "ipomdp(", not on the next line
  CHECK(p.result.diagnostics[2].message == "expected an expression after '='");
  CHECK(p.result.diagnostics[3].message == "expected an expression after '='");
  CHECK(p.result.diagnostics[4].message == "expected '=' or '~' after the setting name");
  // What parsed is kept: the infer statement with its one good setting, the plan, and the
  // experiment without its broken setting. A statement with an error outside a block is dropped.
  REQUIRE(p.result.spec.statements.size() == 3);
  const auto* infer = p.statement(0).as<ast::InferDecl>();
  REQUIRE(infer);
  REQUIRE(infer->block->settings.size() == 1);
  CHECK(infer->block->settings[0].name.name == "samples");
  CHECK(p.statement(1).as<ast::PlanDecl>());
  REQUIRE(p.statement(2).as<ast::ExperimentDecl>());
  CHECK(p.statement(2).as<ast::ExperimentDecl>()->block.settings.empty());
}

TEST_CASE("the error limit stops the parse with a note", "[lang][parser]") {
  std::string text;
  for (int i = 0; i < 20; ++i) text += "plan ;\n";
  Parsed p(text, ParseOptions{5, true});
  REQUIRE(p.result.diagnostics.size() == 5);
  REQUIRE_FALSE(p.result.diagnostics.back().notes.empty());
  CHECK(p.result.diagnostics.back().notes.back().message == "too many errors (5); stopping here");
  CHECK_THAT(p.errors(), Catch::EndsWith("note: too many errors (5); stopping here\n"));
}

TEST_CASE("unknown keywords get a suggestion when one is close", "[lang][parser]") {
  const std::pair<const char*, const char*> typos[] = {
      {"enviroment", "environment"}, {"exprt", "expert"},     {"wrld", "world"},   {"polcy", "policy"},
      {"cuople", "couple"},          {"schedual", "schedule"}, {"infre", "infer"}, {"paln", "plan"},
      {"experimnet", "experiment"},  {"inclde", "include"},   {"PLAN", "plan"}};
  for (const auto& [typo, keyword] : typos) {
    Parsed p(std::string(typo) + " x = 1;");
    REQUIRE(p.result.diagnostics.size() == 1);
    CHECK(p.result.diagnostics[0].message ==
          "unknown statement keyword '" + std::string(typo) + "'; did you mean '" + keyword + "'?");
  }
  Parsed far("zebra x = 1;");
  CHECK(far.result.diagnostics.at(0).message == "unknown statement keyword 'zebra'");
}

TEST_CASE("includes resolve relative to the including file, in memory too", "[lang][parser][include]") {
  SourceManager sm;
  sm.set_disk_access(false);
  sm.add_file("specs/common/protocol.ppl", "experiment { trials = 3; }\ninclude \"../planners.ppl\";\n");
  sm.add_file("specs/planners.ppl", "plan pbvi;\n");
  const FileId root = sm.add_file("specs/main.ppl", "environment t = tiger;\ninclude \"common/protocol.ppl\";\ninfer joint;\n");
  const ParseResult r = parse(sm, root);
  INFO(render(sm, r.diagnostics));
  REQUIRE(r.ok());
  REQUIRE(r.spec.statements.size() == 3);
  const auto* inc = r.spec.statements[1].as<ast::IncludeDecl>();
  REQUIRE(inc);
  CHECK(inc->path.value == "common/protocol.ppl");
  REQUIRE(inc->file != kNoFile);
  CHECK(sm.name(inc->file) == "specs/common/protocol.ppl");
  CHECK(inc->statements.size() == 2);

  const auto flat = ast::flatten(r.spec);
  REQUIRE(flat.size() == 4);
  CHECK(flat[0]->keyword() == "environment");
  CHECK(flat[1]->keyword() == "experiment");
  CHECK(flat[2]->keyword() == "plan");
  CHECK(flat[3]->keyword() == "infer");
  CHECK(flat[2]->span().file == sm.load("specs/planners.ppl").value());

  // Notes name the include chain of a diagnostic in an included file.
  const auto notes = include_notes(sm, flat[2]->span().file);
  REQUIRE(notes.size() == 2);
  CHECK(notes[0].message == "'specs/planners.ppl' included from here");
  CHECK(notes[1].message == "'specs/common/protocol.ppl' included from here");
}

TEST_CASE("include cycles and missing files are errors at the include", "[lang][parser][include]") {
  SourceManager sm;
  sm.set_disk_access(false);
  sm.add_file("b.ppl", "include \"a.ppl\";\n");
  const FileId a = sm.add_file("a.ppl", "include \"b.ppl\";\ninclude \"a.ppl\";\ninclude \"gone.ppl\";\n");
  const ParseResult r = parse(sm, a);
  REQUIRE(r.diagnostics.size() == 3);
  CHECK(r.diagnostics[0].message == "include cycle: a.ppl -> b.ppl -> a.ppl");
  CHECK(sm.name(r.diagnostics[0].span.file) == "b.ppl");
  REQUIRE(r.diagnostics[0].notes.size() == 1);
  CHECK(r.diagnostics[0].notes[0].message == "'b.ppl' included from here");
  CHECK(r.diagnostics[1].message == "include cycle: a.ppl -> a.ppl");
  CHECK(r.diagnostics[2].message == "included file 'gone.ppl' not found (looked for 'gone.ppl')");
  CHECK(sm.position(r.diagnostics[2].span).col == 9);

  SourceManager sm2;
  sm2.set_disk_access(false);
  const ParseResult off = parse(sm2, sm2.add_file("x.ppl", "include \"gone.ppl\";"), ParseOptions{50, false});
  CHECK(off.ok());
  CHECK(off.spec.statements.at(0).as<ast::IncludeDecl>()->file == kNoFile);
}

TEST_CASE("a long include chain stops at the depth limit", "[lang][parser][include]") {
  SourceManager sm;
  sm.set_disk_access(false);
  for (int i = 0; i < kMaxIncludeDepth + 5; ++i)
    sm.add_file(fmt::format("f{}.ppl", i), fmt::format("include \"f{}.ppl\";\n", i + 1));
  const ParseResult r = parse(sm, sm.load("f0.ppl").value());
  REQUIRE(r.diagnostics.size() == 1);
  CHECK(r.diagnostics[0].message == "includes nested too deeply (more than 32 levels)");
}

TEST_CASE("parse_or_throw reports every error through one InputError", "[lang][parser]") {
  SourceManager sm;
  const FileId f = sm.add_file("bad.ppl", "plan ;\ninfer ;\n");
  try {
    parse_or_throw(sm, f);
    FAIL("no exception");
  } catch (const ppi::InputError& e) {
    const std::string what = e.what();
    CHECK_THAT(what, Catch::StartsWith("bad.ppl:1:6: error: expected a planner after 'plan'\n  plan ;\n       ^\n"));
    CHECK_THAT(what, Catch::Contains("bad.ppl:2:7: error: expected an inference approach after 'infer'"));
    CHECK(e.pos().line == 1);
    CHECK(e.message() == "expected a planner after 'plan'");
    const auto* se = dynamic_cast<const SpecError*>(&e);
    REQUIRE(se);
    CHECK(se->diagnostics().size() == 2);
  }
  const FileId good = sm.add_file("good.ppl", "infer joint;");
  CHECK(parse_or_throw(sm, good).statements.size() == 1);
}

TEST_CASE("parse_file reads from disk and refuses a missing file", "[lang][parser]") {
  SourceManager sm;
  const ParseResult r = parse_file(sm, source_dir() / "examples" / "tiger.ppl");
  CHECK(r.ok());
  CHECK(r.spec.statements.size() == 9);
  CHECK_THROWS_AS(parse_file(sm, source_dir() / "examples" / "no-such.ppl"), ppi::UsageError);
  CHECK_THROWS_WITH(parse_file(sm, "/nonexistent/x.ppl"),
                    "cannot read spec file '/nonexistent/x.ppl': No such file or directory");
}

TEST_CASE("deep nesting and long expressions are errors, not crashes", "[lang][parser]") {
  {
    Parsed p("experiment { x = " + std::string(5000, '(') + "1" + std::string(5000, ')') + "; }\ninfer joint;");
    REQUIRE(p.result.diagnostics.size() == 1);
    CHECK(p.result.diagnostics[0].message == "expression nested too deeply (more than 100 levels)");
    CHECK(p.result.spec.statements.size() == 2);  // the block recovered, and the next statement parsed
  }
  {
    Parsed p("schedule s = " + std::string(3000, '-') + "1;");
    REQUIRE(p.result.diagnostics.size() == 1);
    CHECK(p.result.diagnostics[0].message == "expression nested too deeply (more than 100 levels)");
  }
  {
    std::string calls;
    for (int i = 0; i < 300; ++i) calls += "f(a ~ ";
    Parsed p("world M ~ " + calls + "g" + std::string(300, ')') + ";");
    REQUIRE(p.result.diagnostics.size() == 1);
    CHECK(p.result.diagnostics[0].message == "expression nested too deeply (more than 100 levels)");
  }
  {
    std::string sum = "1";
    for (int i = 0; i < 20000; ++i) sum += "+1";
    Parsed p("schedule s = " + sum + ";\nplan pbvi;");
    REQUIRE(p.result.diagnostics.size() == 1);
    CHECK(p.result.diagnostics[0].message == "expression too long (more than 1000 operators in one statement)");
    CHECK(p.result.spec.statements.size() == 1);
  }
  {
    std::string sum = "1";
    for (int i = 0; i < 999; ++i) sum += "*2";
    Parsed p("schedule s = " + sum + ";");
    CHECK(p.result.ok());
  }
}

TEST_CASE("random mutations of the examples never crash and round-trip when valid", "[lang][parser][fuzz]") {
  std::vector<std::string> seeds;
  for (const auto& f : ppl_files(source_dir() / "examples")) seeds.push_back(read_file(f));
  for (const auto& f : ppl_files(golden_dir() / "bad")) seeds.push_back(read_file(f));
  REQUIRE_FALSE(seeds.empty());
  std::mt19937 rng(12345);  // fixed: the test is deterministic
  const std::string alphabet = "(){};,=~|+-*/^.\"\\#e0123456789 \n\tabcxyz_";
  int valid = 0;
  for (int iter = 0; iter < 3000; ++iter) {
    std::string text = seeds[rng() % seeds.size()];
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < edits && !text.empty(); ++k) {
      const std::size_t at = rng() % text.size();
      // Rebuilt by concatenation: g++ 12 warns falsely (-Wrestrict) on std::string::insert here.
      const std::string head = text.substr(0, at), tail = text.substr(at);
      switch (rng() % 4) {
        case 0: text = head + tail.substr(std::min<std::size_t>(tail.size(), 1 + rng() % 8)); break;
        case 1: text = head + alphabet[rng() % alphabet.size()] + tail; break;
        case 2: text[at] = static_cast<char>(rng() % 256); break;
        default: text = head + text.substr(rng() % text.size(), rng() % 40) + tail; break;
      }
    }
    SourceManager sm;
    sm.set_disk_access(false);
    const ParseResult r = parse(sm, sm.add_file("m.ppl", text), ParseOptions{50, false});
    const std::string rendered = render(sm, r.diagnostics);  // must not throw
    INFO("input:\n" << text);
    CHECK(rendered.find("boost") == std::string::npos);
    if (r.ok()) {
      ++valid;
      SourceManager sm2;
      const std::string printed = format_spec(r.spec);
      const ParseResult again = parse(sm2, sm2.add_file("p.ppl", printed), ParseOptions{50, false});
      REQUIRE(again.ok());
      REQUIRE(shape(again.spec, sm2) == shape(r.spec, sm));
    }
  }
  CHECK(valid > 100);
}
