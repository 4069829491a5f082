#pragma once
// Figures drawn by gnuplot: line plots (Figure) and heat maps (HeatMap). render_figure() keeps
// the data and the script beside the images, so that a user can restyle a figure and re-run it:
//   dir/name.csv  the data: a header row, then columns x, y (and se) for each series in turn;
//                 numbers in their shortest round-trip form, missing values as NaN, shorter
//                 series padded with empty cells;
//   dir/name.gp   a standalone gnuplot script reading name.csv: `cd dir && gnuplot name.gp`;
//   dir/name.png, dir/name.svg  its output.

#include <string>
#include <vector>

namespace armrehab::report {

struct Series {
  std::string label;            // legend entry, e.g. the condition "EEB"
  std::vector<double> x, y;     // same length; x finite, y NaN where missing
  std::vector<double> se;       // empty, or same length: a shaded band y +- se (NaN: no band there)
  std::string style = "lines";  // "lines", "linespoints" or "points"
};

struct Figure {
  std::string name;  // file stem: letters, digits, '_', '-', '.'; not starting with '.'
  std::string title;
  std::string xlabel, ylabel;  // with units, e.g. "trial", "Kp [N m/rad]"
  std::vector<Series> series;  // at least one
};

// A string made safe as a file stem: every character outside [A-Za-z0-9_.-] becomes '_', a
// leading '.' too; an empty string becomes "_".
std::string sanitize_name(const std::string& text);

// Writes dir/name.csv and dir/name.gp and runs gnuplot to produce dir/name.png and dir/name.svg.
// dir must exist. Throws std::invalid_argument on a malformed figure (naming it and the series)
// and std::runtime_error naming the figure if a file cannot be written, gnuplot fails (with its
// message) or an image is missing or empty.
void render_figure(const Figure& figure, const std::string& dir);

// How a heat map's values become colours.
enum class Palette {
  kSequential,   // viridis, from the smallest value (dark) to the largest (light)
  kDiverging,    // red below zero, white at zero, blue above, over a range symmetric about zero
  kCategorical,  // values are category indices 0 .. k-1, one colour each, named on the colour bar
};

// Values on a regular grid of cells, drawn as coloured cells (gnuplot `with image`), with lines
// or points over them. render_heat_map() writes, as render_figure() does:
//   dir/name.csv          the cells: a header row, then x, y, value for every cell, x fastest;
//   dir/name_overlay.csv  the overlays, in render_figure()'s CSV layout (only if there are any);
//   dir/name.gp, dir/name.png, dir/name.svg.
struct HeatMap {
  std::string name;  // file stem, as Figure::name
  std::string title;
  std::string xlabel, ylabel;  // with units
  std::string zlabel;          // the colour bar's label, with units
  std::vector<double> x;       // cell centres, increasing and evenly spaced (at least 2)
  std::vector<double> y;       // the same along y
  std::vector<double> z;       // z[j * x.size() + i] at (x[i], y[j]); NaN: a blank cell
  Palette palette = Palette::kSequential;
  std::vector<std::string> categories;  // kCategorical: the name of each index (at least one)
  bool equal_scale = true;              // one unit as long on both axes (maps of positions)
  std::vector<Series> overlays;         // drawn over the cells, each with its legend entry
};

// Writes and renders a heat map as above. Throws std::invalid_argument on a malformed map (naming
// it, and the overlay at fault) and std::runtime_error as render_figure() does.
void render_heat_map(const HeatMap& map, const std::string& dir);

}  // namespace armrehab::report
