// The progress display of `ppi infer` (app/progress.hpp): the terminal line and the plain lines.
#include <catch2/catch.hpp>

#include <sstream>

#include "app/progress.hpp"

using namespace ppi;
using namespace ppi::cli;

namespace {
UpdateRecord row(int trial, int update, long long n, double ret) {
  UpdateRecord r;
  r.trial = trial;
  r.update = update;
  r.n = n;
  r.test_return = {ret, 1.5, 4};
  r.seconds_inference = 1.0;
  return r;
}
}  // namespace

TEST_CASE("progress: durations read as seconds, minutes or hours", "[progress]") {
  CHECK(format_duration(42.4) == "42s");
  CHECK(format_duration(192) == "3m12s");
  CHECK(format_duration(3840) == "1h04m");
  CHECK(format_duration(-1) == "?");
}

TEST_CASE("progress: off a terminal, one plain line per update and no control codes", "[progress]") {
  std::ostringstream out;
  {
    Progress p(out, false, 2, 1000);
    p.update(row(1, 1, 100, -3.25));
    p.update(row(2, 1, 104, 7.5));
    p.note("a note");
    p.finish();
  }
  const std::string s = out.str();
  CHECK(s == "  trial 1/2 update   1  n =    100  expert steps     0  test return -3.25 ± 1.5  (1.0 s)\n"
             "  trial 2/2 update   1  n =    104  expert steps     0  test return 7.5 ± 1.5  (1.0 s)\n"
             "a note\n");
  CHECK(s.find('\r') == std::string::npos);
  CHECK(s.find('\x1b') == std::string::npos);
}

TEST_CASE("progress: on a terminal, one line redrawn in place with the time left", "[progress]") {
  std::ostringstream out;
  Progress p(out, true, 2, 1000);
  CHECK_THAT(p.status_line(5), Catch::Contains("trial 1/2") && Catch::Contains("test return -") &&
                                   Catch::Contains("time left: after the first update"));
  p.update(row(1, 1, 250, -3.25));
  p.update(row(2, 1, 250, 7.5));
  // 500 of 2000 interactions in 60 s: 180 s left.
  const std::string line = p.status_line(60);
  CHECK_THAT(line, Catch::Contains("trial 2/2") && Catch::Contains("n 250/1000") && Catch::Contains("test return 7.5 ± 1.5") &&
                       Catch::Contains("updates 2") && Catch::Contains("trials done 0/2") && Catch::Contains("1m00s elapsed") &&
                       Catch::Contains("~3m00s left"));
  p.trial_done(1);
  CHECK_THAT(p.status_line(60), Catch::Contains("trials done 1/2") && Catch::Contains("~36s left"));  // 1250 of 2000 in 60 s
  // A resumed run counts what its checkpoints hold, and prints nothing for it.
  Progress resumed(out, false, 2, 1000);
  const auto before = out.str().size();
  resumed.restore(1, 1000, true);
  resumed.restore(2, 500, false);
  CHECK_THAT(resumed.status_line(30), Catch::Contains("trials done 1/2") && Catch::Contains("~10s left"));
  CHECK(out.str().size() == before);
  resumed.finish();
  p.finish();
  const std::string s = out.str();
  CHECK(s.find('\r') != std::string::npos);
  CHECK(s.find("\x1b[K") != std::string::npos);
  CHECK(s.find('\n') == std::string::npos);  // redrawn in place, never scrolled
  CHECK(s.substr(s.size() - 4) == "\r\x1b[K");  // finish leaves a clean line
}
