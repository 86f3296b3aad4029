#pragma once
// The report's plots as SVG text, written here rather than by a plotting library so that they are
// byte-identical on every machine (fixed-point coordinates) and need nothing installed.

#include <string>
#include <vector>

namespace hilemu::sweep {

struct Point {
  double x = 0.0;
  double y = 0.0;
};

// A scatter of one metric against one parameter, points joined in x order; NaN points left out.
std::string scatter_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                        std::vector<Point> points);

struct TornadoBar {
  std::string label;            // the parameter
  std::vector<double> levels;   // the percentages applied, e.g. -15 -10 10 15
  std::vector<double> changes;  // the metric's change from the base case, in %, one per level
};

// A tornado chart: one row per parameter, largest swing on top, a bar per level from 0 to its change
// (larger perturbations lighter, behind); the x axis is the change of the metric in %.
std::string tornado_svg(const std::string& title, std::vector<TornadoBar> bars);

}  // namespace hilemu::sweep
