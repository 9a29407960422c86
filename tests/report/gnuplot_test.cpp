// Drawing with gnuplot (report/gnuplot.hpp, report/learning_curves.hpp): the files are valid PNG
// and SVG pictures of the documented sizes with something drawn on them.
#include <catch2/catch.hpp>
#include <png.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "report/gnuplot.hpp"
#include "report/learning_curves.hpp"

using namespace ppi::report;
namespace fs = std::filesystem;

namespace {

struct Picture {
  unsigned width = 0, height = 0;
  long long coloured = 0;  ///< pixels that are neither white nor grey (the curves and bands)
  long long non_white = 0;
};

/// Decodes a PNG with libpng's simplified API.
Picture read_png(const fs::path& p) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  REQUIRE(png_image_begin_read_from_file(&image, p.c_str()) != 0);
  image.format = PNG_FORMAT_RGB;
  std::vector<png_byte> pixels(PNG_IMAGE_SIZE(image));
  REQUIRE(png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr) != 0);
  Picture out{image.width, image.height, 0, 0};
  for (std::size_t i = 0; i + 2 < pixels.size(); i += 3) {
    const int r = pixels[i], g = pixels[i + 1], b = pixels[i + 2];
    if (r < 250 || g < 250 || b < 250) ++out.non_white;
    if (std::max({r, g, b}) - std::min({r, g, b}) > 40) ++out.coloured;
  }
  return out;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CurveSeries series(const std::string& approach, double level) {
  CurveSeries s;
  s.approach = approach;
  for (int u = 1; u <= 10; ++u) {
    s.x.push_back(100.0 * u);
    s.mean.push_back(level + u);
    s.low.push_back(level + u - 3);
    s.high.push_back(level + u + 3);
    s.trials.push_back(4);
  }
  return s;
}

}  // namespace

TEST_CASE("learning curves render as a PNG and an SVG of the documented sizes", "[report]") {
  const fs::path d = fs::temp_directory_path() / ("ppi_plot_" + std::to_string(::getpid()));
  fs::remove_all(d);
  CurveReferences refs;
  refs.iterations = 1000;
  refs.expert_until = 750;
  refs.finals = {{"random", -40}, {"true_model", 12}};
  draw(curves_plot("tiger", {series("joint", -20), series("ipomdp", -30)}, refs), d / "curves");
  const Picture png = read_png(d / "curves.png");
  CHECK(png.width == static_cast<unsigned>(kPngWidth));
  CHECK(png.height == static_cast<unsigned>(kPngHeight));
  const long long total = static_cast<long long>(png.width) * png.height;
  CHECK(png.non_white > total / 100);   // axes, text, curves
  CHECK(png.coloured > total / 200);    // the two bands and lines are in colour
  CHECK(png.non_white < total * 3 / 4);  // and the background is still white
  const std::string svg = slurp(d / "curves.svg");
  CHECK_THAT(svg, Catch::Contains("<svg") && Catch::Contains("width=\"640\"") && Catch::Contains("height=\"420\"") &&
                      Catch::Contains("</svg>") && Catch::Contains("App. 3") && Catch::Contains("iPOMDP") &&
                      Catch::Contains("expert demonstrations stop") && Catch::Contains("interactions with the environment"));
  CHECK(svg.find("<path") != std::string::npos);
  // No scratch files left beside the pictures.
  int files = 0;
  for (const auto& e : fs::directory_iterator(d)) files += e.is_regular_file() || e.is_directory() ? 1 : 0;
  CHECK(files == 2);
  fs::remove_all(d);
}

TEST_CASE("learning curves: the y range is padded in the scale of the curves and references", "[report]") {
  const auto yrange = [](const PlotJob& job) {
    const auto at = job.commands.find("set yrange [");
    REQUIRE(at != std::string::npos);
    double lo = 0, hi = 0;
    REQUIRE(std::sscanf(job.commands.c_str() + at, "set yrange [%lf:%lf]", &lo, &hi) == 2);
    return std::pair{lo, hi};
  };
  CurveSeries small;  // rewards per step of a hundredth, as on hallway
  small.approach = "ipomdp";
  small.x = {100, 200, 300};
  small.mean = {0.006, 0.02, 0.03};
  small.low = small.mean;
  small.high = small.mean;
  small.trials = {10, 10, 10};
  CurveReferences refs;
  refs.measure = CurveMeasure::per_step;
  refs.finals = {{"random", 0.0115}, {"true_model", 0.0898}};
  const auto [lo, hi] = yrange(curves_plot("hallway", {small}, refs));
  CHECK(lo < 0.006);
  CHECK(hi > 0.0898);
  CHECK(hi - lo < 0.2);  // the curves fill the frame: padding is a third of their span each side
  CHECK_THAT(hi - lo, Catch::Matchers::WithinRel(1.7 * (0.0898 - 0.006), 1e-6));
  CurveSeries flat = small;  // one value throughout: a band around it, not a zero-height range
  flat.mean = {5, 5, 5};
  const auto [flat_lo, flat_hi] = yrange(curves_plot("flat", {flat}, {}));
  CHECK(flat_lo < 5);
  CHECK(flat_hi > 5);
  flat.mean = {0, 0, 0};
  const auto [zero_lo, zero_hi] = yrange(curves_plot("zero", {flat}, {}));
  CHECK(zero_lo < 0);
  CHECK(zero_hi > 0);
}

TEST_CASE("learning curves: the key goes to the corner where it hides the least", "[report]") {
  const auto key = [](const PlotJob& job) {
    const auto at = job.commands.find("set key ");
    REQUIRE(at != std::string::npos);
    return job.commands.substr(at, job.commands.find('\n', at) - at);
  };
  CurveSeries rising;  // from the bottom left to the top right: the bottom right is empty
  rising.approach = "ipomdp";
  for (int u = 1; u <= 25; ++u) {
    rising.x.push_back(100.0 * u);
    rising.mean.push_back(u);
  }
  rising.low = rising.high = rising.mean;
  rising.trials.assign(rising.x.size(), 10);
  CurveReferences refs;
  refs.iterations = 2500;
  CHECK(key(curves_plot("rising", {rising}, refs)) == "set key bottom right opaque box");
  // Flat low curves under high reference lines, as on hallway: the key goes to a top corner, over
  // the reference lines rather than the curves.
  CurveSeries low = rising;
  for (int u = 0; u < 25; ++u) low.mean[static_cast<std::size_t>(u)] = 0.01 + 0.001 * u;
  low.low = low.high = low.mean;
  refs.finals = {{"random", 0.0115}, {"true_model", 0.09}, {"expert", 0.09}};
  refs.expert_until = 1875;
  CurveSeries a1 = low, a2 = low, em = low;
  a1.approach = "weighted_plan", a2.approach = "weighted_policy", em.approach = "em";
  const std::string hallway = key(curves_plot("hallway", {low, a1, a2, em}, refs));  // a key of 7 entries
  CHECK(hallway != "set key bottom right opaque box");
  CHECK(hallway != "set key bottom left opaque box");
}

TEST_CASE("a missing gnuplot is an error that says what to install", "[report]") {
  const fs::path d = fs::temp_directory_path() / ("ppi_plot_missing_" + std::to_string(::getpid()));
  ::setenv("PPI_GNUPLOT", "/nonexistent/gnuplot", 1);
  CHECK_FALSE(gnuplot_available());
  CHECK_THROWS_WITH(draw(curves_plot("tiger", {}, {}), d / "curves"), Catch::Contains("apt-get install gnuplot-nox"));
  ::unsetenv("PPI_GNUPLOT");
  CHECK_FALSE(fs::exists(d / "curves.png"));
  CHECK(gnuplot_available());
  fs::remove_all(d);
}

TEST_CASE("learning curves per step: each update's reward per step, rows without it left out, labelled so", "[report]") {
  RunRecord a, b;
  for (int u = 1; u <= 2; ++u) {
    CurvePoint p;
    p.trial = 1;
    p.update = u;
    p.n = 100 * u;
    p.test_return = 50.0 * u;
    p.test_per_step = 1.0 * u;
    a.curves.push_back(p);
    p.trial = 2;
    p.test_per_step = 3.0 * u;
    a.curves.push_back(p);
    p.trial = 3;
    p.test_per_step = std::nan("");  // a run directory written before the reward per step was recorded
    b.curves.push_back(p);
  }
  const CurveSeries per_step = aggregate_curve("ipomdp", {&a, &b}, CurveMeasure::per_step);
  REQUIRE(per_step.mean.size() == 2);
  CHECK(per_step.mean[0] == Approx(2.0));
  CHECK(per_step.mean[1] == Approx(4.0));
  CHECK(per_step.trials[0] == 2);
  const CurveSeries returns = aggregate_curve("ipomdp", {&a, &b});
  CHECK(returns.mean[1] == Approx(100.0));
  CHECK(returns.trials[1] == 3);
  CurveReferences refs;
  refs.measure = CurveMeasure::per_step;
  CHECK_THAT(curves_plot("tiger", {per_step}, refs).commands, Catch::Contains("test reward per step"));
  CHECK_THAT(curves_plot("tiger", {returns}, {}).commands, Catch::Contains("test return per episode"));
}

TEST_CASE("a picture's title names a long problem call by its entry, a short one in full", "[report]") {
  CHECK(title_name("rocksample(n = 4, k = 4)") == "rocksample(n = 4, k = 4)");
  CHECK(title_name("tiger") == "tiger");
  const std::string snake = "snake(segments = 10, lateral_friction = 20, longitudinal_friction = 1, turns = 3)";
  CHECK(title_name(snake) == "snake(...)");
  CHECK_THAT(curves_plot(snake, {}, CurveReferences{}).commands, Catch::Contains("set title 'snake(...): test return during learning'"));
}
