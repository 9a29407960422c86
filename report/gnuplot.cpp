#include "report/gnuplot.hpp"

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>

#include "runtime/output.hpp"

namespace ppi::report {
namespace {

namespace fs = std::filesystem;

std::string executable() {
  const char* env = std::getenv("PPI_GNUPLOT");
  return env && *env ? env : "gnuplot";
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// Runs gnuplot on `script` inside `dir`; throws PlotError with its stderr on failure.
void run_gnuplot(const fs::path& dir, const std::string& script) {
  const fs::path file = dir / "plot.gp", err = dir / "gnuplot.err";
  write_file_atomic(file, script);
  const std::string cmd = fmt::format("cd {} && {} plot.gp </dev/null >/dev/null 2>gnuplot.err", shell_quote(dir.string()),
                                      shell_quote(executable()));
  const int raw = std::system(cmd.c_str());
  const int status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128;
  if (status == 127)
    throw PlotError(fmt::format("cannot run '{}': gnuplot is not installed (Debian: apt-get install gnuplot-nox, or set PPI_GNUPLOT)",
                                executable()));
  if (status != 0) throw PlotError(fmt::format("gnuplot failed (exit {}): {}", status, read_file(err).value_or("")));
}

}  // namespace

std::string gnuplot_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string plot_command(const std::vector<std::string>& items) {
  if (items.empty()) return "plot NaN notitle\n";
  std::string cmd = "plot ";
  for (std::size_t i = 0; i < items.size(); ++i) cmd += (i ? ", \\\n     " : "") + items[i];
  return cmd + "\n";
}

std::string data_field(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string(); }

const std::string& line_colour(std::size_t i) {
  static const std::vector<std::string> colours = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"};
  return colours[i % colours.size()];
}

bool gnuplot_available() {
  const std::string cmd = fmt::format("{} -e 'exit' </dev/null >/dev/null 2>&1", shell_quote(executable()));
  return std::system(cmd.c_str()) == 0;
}

void draw(const PlotJob& job, const fs::path& stem, int png_width, int png_height, int svg_width, int svg_height) {
  const fs::path out_dir = stem.parent_path().empty() ? fs::path(".") : stem.parent_path();
  fs::create_directories(out_dir);
  // A scratch directory beside the outputs (same file system: the renames are atomic).
  const fs::path scratch = out_dir / fmt::format(".plot-{}-{}", stem.filename().string(), ::getpid());
  fs::remove_all(scratch);
  fs::create_directories(scratch);
  try {
    for (const auto& [name, content] : job.data) write_file_atomic(scratch / name, content);
    const std::string script = fmt::format(
        "set encoding utf8\n"
        "set terminal pngcairo size {},{} noenhanced font 'Sans,16' linewidth 2\n"
        "set output 'picture.png'\n{}\n"
        "unset output\n"
        "set terminal svg size {},{} dynamic noenhanced font 'Sans,11' linewidth 1.5 background rgb 'white'\n"
        "set output 'picture.svg'\n{}\nunset output\n",
        png_width, png_height, job.commands, svg_width, svg_height, job.commands);
    run_gnuplot(scratch, script);
    fs::rename(scratch / "picture.png", fs::path(stem.string() + ".png"));
    fs::rename(scratch / "picture.svg", fs::path(stem.string() + ".svg"));
  } catch (...) {
    std::error_code ec;
    fs::remove_all(scratch, ec);
    throw;
  }
  std::error_code ec;
  fs::remove_all(scratch, ec);
}

}  // namespace ppi::report
