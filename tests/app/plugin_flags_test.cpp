// --plugin and --problems take one value per use and may be repeated; the words after them stay
// positional arguments (`ppi kernels --plugin LIB NAME` once read NAME as a second plugin).
#include <catch2/catch.hpp>

#include <string>

#include "app_runner.hpp"

namespace {

const std::string kPlugin = PPI_CUSTOM_KERNEL_PLUGIN;
const std::string kSource = PPI_SOURCE_DIR;
const std::string kStickySpec = kSource + "/examples/custom_kernel/sticky.ppl";
const std::string kTigerSpec = kSource + "/examples/tiger.ppl";

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

}  // namespace

TEST_CASE("plugin flags: ppi kernels --plugin LIB NAME lists NAME from the plugin", "[cli][registry]") {
  for (const std::string& args : {"kernels --plugin " + kPlugin + " sticky_dirichlet",
                                  "kernels --plugin=" + kPlugin + " sticky_dirichlet",
                                  "kernels sticky_dirichlet --plugin " + kPlugin}) {
    INFO(args);
    const auto r = run_ppi(args);
    CHECK(r.status == 0);
    CHECK(r.err.empty());
    CHECK_THAT(r.out, Catch::Contains("sticky_dirichlet(") && Catch::Contains("[from " + kPlugin + "]"));
    CHECK(count(r.out, "[from ") == 1);  // only the entry asked for
    CHECK_THAT(r.out, !Catch::Contains("ipomdp("));
  }
  const auto two = run_ppi("kernels --plugin " + kPlugin + " sticky_dirichlet sticky_gibbs");
  CHECK(two.status == 0);
  CHECK(count(two.out, "[from ") == 2);
  // A name the plugin does not define is a name error, not a plugin that cannot be loaded.
  const auto typo = run_ppi("kernels --plugin " + kPlugin + " sticky_dirichlett");
  CHECK(typo.status == 2);
  CHECK_THAT(typo.err, Catch::Contains("no registry entry is named 'sticky_dirichlett'; did you mean 'sticky_dirichlet'?"));
}

TEST_CASE("plugin flags: ppi check --plugin LIB SPEC and --problems DIR SPEC, in any order", "[cli][registry]") {
  for (const std::string& args : {"check --plugin " + kPlugin + " " + kStickySpec, "check " + kStickySpec + " --plugin " + kPlugin,
                                  "check --plugin " + kPlugin + " --problems " + PPI_PROBLEMS_DIR + " " + kStickySpec}) {
    INFO(args);
    const auto r = run_ppi(args);
    CHECK(r.status == 0);
    CHECK_THAT(r.out, Catch::Contains("sticky.ppl: OK (infer ipomdp"));
  }
  for (const std::string& args : {"check --problems " + std::string(PPI_PROBLEMS_DIR) + " " + kTigerSpec,
                                  "check --problems /no/such/dir --problems " + std::string(PPI_PROBLEMS_DIR) + " " + kTigerSpec}) {
    INFO(args);
    const auto r = run_ppi(args);
    CHECK(r.status == 0);
    CHECK_THAT(r.out, Catch::Contains("tiger.ppl: OK (infer joint"));
  }
}

TEST_CASE("plugin flags: --plugin A --plugin B loads both, in order, before the positional names", "[cli][registry]") {
  // The second file is read as a plugin (and named in the error), the name after it is not.
  const auto missing = run_ppi("kernels --plugin " + kPlugin + " --plugin /no/such/libx.so sticky_dirichlet");
  CHECK(missing.status == 2);
  CHECK_THAT(missing.err, Catch::StartsWith("ppi: error: cannot load plugin '/no/such/libx.so': no such file"));
  // The same plugin twice: both loads happen, and the second one's names are taken.
  const auto twice = run_ppi("kernels --plugin " + kPlugin + " --plugin " + kPlugin + " sticky_dirichlet");
  CHECK(twice.status == 2);
  CHECK_THAT(twice.err, Catch::Contains("cannot register world-model prior 'sticky_dirichlet': the name is taken"));
  CHECK_THAT(twice.err, !Catch::Contains("cannot load plugin 'sticky_dirichlet'"));
  // A --plugin without a value is a usage error.
  CHECK(run_ppi("kernels --plugin").status == 2);
}
