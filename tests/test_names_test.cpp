// ctest runs each Catch2 test case by name (catch_discover_tests). CMake splits lists on ';' and
// treats '[' ']' as brackets, so a name holding them silently merges neighbouring tests into one;
// a name starting with '-' is read by Catch as a command-line option.
#include <catch2/catch.hpp>

TEST_CASE("test case names are safe for ctest discovery", "[meta]") {
  for (const auto& tc : Catch::getAllTestCasesSorted(*Catch::getCurrentContext().getConfig())) {
    INFO(tc.name);
    CHECK(tc.name.find_first_of("[];") == std::string::npos);
    CHECK_FALSE(tc.name.starts_with("-"));
  }
}
