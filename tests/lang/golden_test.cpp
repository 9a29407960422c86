// Golden tests of the front end. Three folders are iterated:
//   tests/lang/golden/*.ppl      -> *.ast   (the tree of a valid spec, with spans)
//   tests/lang/golden/bad/*.ppl  -> *.err   (the exact diagnostics of a malformed spec)
//   examples/*.ppl               -> tests/lang/golden/examples/*.ast
// Files in inc/ subfolders are only included, never iterated. To regenerate every expected file
// after a deliberate change: PPI_UPDATE_GOLDEN=1 build/tests/ppi_tests "[golden]", then review
// the diff.
#include <catch2/catch.hpp>

#include "lang/diagnostics.hpp"
#include "lang_helpers.hpp"

using namespace lang_test;

namespace {

/// Parses `file` under the display name `display`, as the CLI would.
ParseResult parse_named(SourceManager& sm, const fs::path& file, const std::string& display,
                        const ParseOptions& options = {}) {
  std::string why;
  const auto id = sm.load(file, &why, display);
  REQUIRE(id);
  return parse(sm, *id, options);
}

/// The valid specs: their tree matches, their spans are sound, and printing them back as .ppl
/// gives the same tree (and printing is idempotent).
void check_good(const fs::path& file, const std::string& display, const fs::path& expected) {
  INFO("spec " << file.string());
  SourceManager sm;
  const ParseResult r = parse_named(sm, file, display);
  INFO(render(sm, r.diagnostics));
  CHECK(r.diagnostics.empty());
  compare_with_golden(expected, print_tree(r.spec, sm));

  SpanChecker spans(sm);
  spans.spec(r.spec);
  for (const std::string& f : spans.failures()) FAIL_CHECK(f);

  // Round trip, without following includes (the printed text lives in memory).
  SourceManager sm1, sm2;
  const ParseResult direct = parse(sm1, *sm1.load(file), ParseOptions{50, false});
  const std::string printed = format_spec(direct.spec);
  const ParseResult again = parse(sm2, sm2.add_file("printed.ppl", printed), ParseOptions{50, false});
  INFO("printed:\n" << printed);
  CHECK(again.diagnostics.empty());
  CHECK(shape(again.spec, sm2) == shape(direct.spec, sm1));
  CHECK(format_spec(again.spec) == printed);
}

}  // namespace

TEST_CASE("golden: valid specs parse to their expected trees", "[lang][golden]") {
  const auto files = ppl_files(golden_dir());
  REQUIRE(files.size() >= 8);
  for (const fs::path& f : files) {
    fs::path expected = f;
    expected.replace_extension(".ast");
    check_good(f, f.filename().string(), expected);
  }
}

TEST_CASE("golden: every example spec parses to its expected tree", "[lang][golden]") {
  const auto files = ppl_files(source_dir() / "examples");
  REQUIRE(files.size() >= 6);
  for (const fs::path& f : files) {
    const fs::path expected = golden_dir() / "examples" / (f.stem().string() + ".ast");
    check_good(f, "examples/" + f.filename().string(), expected);
  }
}

TEST_CASE("golden: malformed specs give their exact diagnostics", "[lang][golden]") {
  const auto files = ppl_files(golden_dir() / "bad");
  REQUIRE(files.size() >= 25);
  for (const fs::path& f : files) {
    INFO("spec " << f.string());
    SourceManager sm;
    const ParseResult r = parse_named(sm, f, "bad/" + f.filename().string());
    CHECK_FALSE(r.ok());
    const std::string text = render(sm, r.diagnostics);
    // Every message is in plain words: no parser internals leak into it.
    CHECK(text.find("boost") == std::string::npos);
    const bool no_internal_key = text.find('@') == std::string::npos || f.filename() == "stray_character.ppl";
    CHECK(no_internal_key);
    fs::path expected = f;
    expected.replace_extension(".err");
    compare_with_golden(expected, text);
  }
}
