#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdlib>

#include "lang/diagnostics.hpp"
#include "lang_helpers.hpp"

using namespace lang_test;

namespace {

/// A fresh directory under the system temp dir, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    static int counter = 0;
    path = fs::temp_directory_path() / ("ppi_lang_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  fs::path write(const std::string& rel, const std::string& text) const {
    const fs::path p = path / rel;
    fs::create_directories(p.parent_path());
    write_file(p, text);
    return p;
  }
};

}  // namespace

TEST_CASE("offsets map to lines and byte columns", "[lang][source]") {
  SourceManager sm;
  const FileId f = sm.add_file("f.ppl", "ab\r\ncd\n\nlast");
  CHECK(sm.line_col(f, 0) == LineCol{1, 1});
  CHECK(sm.line_col(f, 2) == LineCol{1, 3});
  CHECK(sm.line_col(f, 4) == LineCol{2, 1});
  CHECK(sm.line_col(f, 7) == LineCol{3, 1});
  CHECK(sm.line_col(f, 8) == LineCol{4, 1});
  CHECK(sm.line_col(f, 12) == LineCol{4, 5});
  CHECK(sm.line_col(f, 999) == LineCol{4, 5});
  CHECK(sm.line(f, 1) == "ab");
  CHECK(sm.line(f, 3).empty());
  CHECK(sm.line(f, 4) == "last");
  CHECK(sm.line(f, 5).empty());
  const Span s{f, 4, 6};
  CHECK(sm.slice(s) == "cd");
  CHECK(sm.position(s).file == "f.ppl");
  CHECK(sm.position(s).line == 2);
  CHECK(sm.end_position(s).col == 3);
  CHECK(sm.position(Span{}).line == 0);
  CHECK(join(Span{f, 4, 6}, Span{f, 8, 12}) == Span{f, 4, 12});
  CHECK(join(Span{}, Span{f, 1, 2}) == Span{f, 1, 2});
}

TEST_CASE("in-memory files are found by name, once", "[lang][source]") {
  SourceManager sm;
  const FileId a = sm.add_file("dir/a.ppl", "x");
  CHECK(sm.add_file("dir/./a.ppl", "other") == a);
  CHECK(sm.text(a) == "x");
  CHECK(sm.load("dir/a.ppl") == a);
  sm.set_disk_access(false);
  std::string why;
  CHECK_FALSE(sm.load("/etc/hostname", &why));
  CHECK(why == "No such file or directory");
  CHECK(sm.resolve(a, "a.ppl") == fs::path("dir/a.ppl"));
  CHECK_FALSE(sm.resolve(a, "b.ppl"));
}

TEST_CASE("paths resolve relative to the spec, then along the search path", "[lang][source]") {
  TempDir t;
  t.write("specs/tiger.ppl", "environment t = pomdp(\"tiger.95.POMDP\");");
  t.write("specs/local.POMDP", "");
  t.write("problems/tiger.95.POMDP", "");
  t.write("more/tiger.95.POMDP", "");
  t.write("more/only_here.POMDP", "");
  SourceManager sm;
  std::string why;
  const auto spec = sm.load(t.path / "specs/tiger.ppl", &why, std::string("specs/tiger.ppl"));
  REQUIRE(spec);
  CHECK(sm.name(*spec) == "specs/tiger.ppl");
  const std::vector<fs::path> search = {t.path / "problems", t.path / "more"};
  CHECK(sm.resolve(*spec, "local.POMDP", search) == t.path / "specs/local.POMDP");
  CHECK(sm.resolve(*spec, "tiger.95.POMDP", search) == t.path / "problems/tiger.95.POMDP");
  CHECK(sm.resolve(*spec, "only_here.POMDP", search) == t.path / "more/only_here.POMDP");
  CHECK(sm.resolve(*spec, (t.path / "more/only_here.POMDP").string()) == t.path / "more/only_here.POMDP");
  CHECK_FALSE(sm.resolve(*spec, "missing.POMDP", search));
  CHECK_FALSE(sm.resolve(*spec, "", search));
  CHECK_FALSE(sm.resolve(*spec, "../problems", search));  // a directory is not a problem file
  CHECK(sm.relative_to(*spec, "../x.ppl") == (t.path / "x.ppl").lexically_normal());

  // The same file reached by two paths is one file.
  const auto again = sm.load(t.path / "specs/../specs/tiger.ppl");
  CHECK(again == spec);
  CHECK_FALSE(sm.load(t.path / "specs", &why));
  CHECK(why == "Is a directory");
  CHECK_FALSE(sm.load(t.path / "nope.ppl", &why));
  CHECK(why == "No such file or directory");

  // An included file is named after its includer's display name.
  const auto inc = sm.load_relative(*spec, "../problems/tiger.95.POMDP");
  REQUIRE(inc);
  CHECK(sm.name(*inc) == "problems/tiger.95.POMDP");
}

TEST_CASE("a spec file's leading UTF-8 byte-order mark is dropped, positions count from after it", "[lang][source]") {
  TempDir t;
  t.write("bom.ppl", "\xEF\xBB\xBF" "environment tiger;\n");
  SourceManager sm;
  const auto f = sm.load(t.path / "bom.ppl");
  REQUIRE(f);
  CHECK(sm.text(*f) == "environment tiger;\n");
  t.write("mid.ppl", "environment \xEF\xBB\xBFtiger;\n");  // not leading: kept, and the parser refuses it
  const auto g = sm.load(t.path / "mid.ppl");
  REQUIRE(g);
  CHECK(sm.text(*g).size() == 22);
}

TEST_CASE("the problem search path is the flags, then the environment variable", "[lang][source]") {
  const char* old = std::getenv(kProblemPathVariable);
  const std::string saved = old ? old : "";
  ::setenv(kProblemPathVariable, "/a::/b/c:", 1);
  const std::vector<fs::path> flags = {"/flag"};
  CHECK(problem_search_path(flags) == std::vector<fs::path>{"/flag", "/a", "/b/c"});
  ::unsetenv(kProblemPathVariable);
  CHECK(problem_search_path(flags) == std::vector<fs::path>{"/flag"});
  if (old) ::setenv(kProblemPathVariable, saved.c_str(), 1);
}

TEST_CASE("diagnostics render clang-style with notes", "[lang][source]") {
  SourceManager sm;
  const FileId f = sm.add_file("s.ppl", "plan pbvi(1 2);\n");
  Diagnostic d{Severity::error, Span{f, 12, 13}, "expected ',' or ')' after the argument",
               {{Span{f, 9, 10}, "to match this '('"}, {Span{}, "a note without a place"}}};
  CHECK(render(sm, d) ==
        "s.ppl:1:13: error: expected ',' or ')' after the argument\n"
        "  plan pbvi(1 2);\n"
        "              ^\n"
        "s.ppl:1:10: note: to match this '('\n"
        "  plan pbvi(1 2);\n"
        "           ^\n"
        "note: a note without a place");
  const std::vector<Diagnostic> ds = {d, Diagnostic{Severity::warning, Span{f, 0, 4}, "w", {}}};
  CHECK(error_count(ds) == 1);
  CHECK_THAT(render(sm, ds), Catch::EndsWith("s.ppl:1:1: warning: w\n  plan pbvi(1 2);\n  ^\n"));
  const SpecError e(sm, ds);
  CHECK(std::string(e.what()) == render(sm, ds).substr(0, render(sm, ds).size() - 1));
  CHECK(e.pos().col == 13);
}

TEST_CASE("closest_match suggests plausible typos only", "[lang][source]") {
  const std::string_view words[] = {"burnin", "samples", "thin", "chains"};
  CHECK(closest_match("burnni", words) == "burnin");
  CHECK(closest_match("burn_in", words) == "burnin");
  CHECK(closest_match("sample", words) == "samples");
  CHECK(closest_match("Thin", words) == "thin");
  CHECK(closest_match("chain", words) == "chains");
  CHECK_FALSE(closest_match("iterations", words));
  CHECK_FALSE(closest_match("", words));
  CHECK_FALSE(closest_match("x", words));
}
