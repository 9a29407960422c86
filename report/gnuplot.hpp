#pragma once
// Drawing with gnuplot (the Debian package gnuplot-nox): a script and its data files are written
// to a scratch directory, gnuplot runs once per terminal (PNG through cairo, SVG), and each
// picture is renamed into place, so a reader never sees a half-written file. PPI_GNUPLOT names
// another executable.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace ppi::report {

/// gnuplot could not be run or failed; what() says why and what to install.
class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A picture to draw: the plotting commands after `set terminal`/`set output`, and the data files
/// they read (written beside the script; refer to them by name).
struct PlotJob {
  std::string commands;
  std::vector<std::pair<std::string, std::string>> data;  ///< file name, content
};

/// The sizes and fonts both pictures use: PNG 1000 × 640 px (readable at one paper column),
/// SVG 640 × 420.
inline constexpr int kPngWidth = 1000, kPngHeight = 640, kSvgWidth = 640, kSvgHeight = 420;

/// Draws `job` into STEM.png and STEM.svg (the default: both). Throws PlotError.
void draw(const PlotJob& job, const std::filesystem::path& stem, int png_width = kPngWidth, int png_height = kPngHeight,
          int svg_width = kSvgWidth, int svg_height = kSvgHeight);

/// Whether gnuplot can be run here (for messages; draw() says the same by throwing).
bool gnuplot_available();

/// Quotes a string for a gnuplot script ('...' with '' for ').
std::string gnuplot_quote(const std::string& s);

/// A number for a data file: shortest round-trip text, empty (gnuplot: missing) when not finite.
std::string data_field(double v);

/// `plot A, \ B, ...`: one plot command of the given items, a line each ("NaN notitle" when there
/// are none, so that an empty picture still draws its frame).
std::string plot_command(const std::vector<std::string>& items);

/// The i-th line colour (Okabe–Ito: distinguishable by colour-blind readers and in greyscale).
const std::string& line_colour(std::size_t i);

}  // namespace ppi::report
