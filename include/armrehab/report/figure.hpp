#pragma once
// Figures drawn by gnuplot. render_figure() keeps the data and the script beside the images, so
// that a user can restyle a figure and re-run it:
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

}  // namespace armrehab::report
