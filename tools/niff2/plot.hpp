// An SVG plot of one keyed channel of an AnimGroup: every component over time, sampled with the
// reference rules (SEMANTICS §1, the raw interpolated components before any normalisation),
// keys marked, HERMITE tangents drawn as short segments at each key, axes with tick labels and
// a legend. `niff2 plot` writes it; `niff2 bench --plot` draws its chart with plot_series.
//
//   auto plot = niff2::plot::plot_channel(group, niff2::Channel::kTranslation, {});
//   if (plot.svg.empty()) report(plot.error); else write(plot.svg);
//
// Element classes, for tools that read the SVG: one `polyline.curve` per component, one
// `circle.key` per key in range and component, one `line.tangent` per (key, component) whose
// differential a HERMITE segment uses (the key's own type is HERMITE and it is not the last
// key, or the key before it is HERMITE), `line.tick` / `text.tick-label` per tick, `g.legend`.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "niff2/file.hpp"

namespace niff2::plot {

// Component labels: Translation → x, y, z; RotateAxis → axis_x, axis_y, axis_z, angle;
// RotateX/Y/Z → angle; OrientationXY → x_axis_x ... y_axis_z.
std::vector<std::string> component_names(Channel channel);

struct PlotOptions {
  std::optional<double> from, to;  // frames; default the channel's first and last key
  double width = 960, height = 540;
  std::string title;  // default "AnimGroup <name>: <channel>"
};

struct Plot {
  std::string svg;    // empty on error
  std::string error;  // why there is no plot: no keys, keys not increasing, bad range
  double from = 0, to = 0;
  std::size_t components = 0;  // polylines
  std::size_t samples = 0;     // points per polyline
  std::size_t keys = 0;        // keys inside [from, to] (markers = keys · components)
  std::size_t tangents = 0;    // tangent segments
};

Plot plot_channel(const AnimGroup& group, Channel channel, const PlotOptions& options);

// A line chart of measured series (`niff2 bench --plot`): one polyline with a marker at each
// point per series, a legend, the y axis from 0. Element classes: one `polyline.series` and one
// `circle.point` per point (attributes data-series, data-x, data-y), `g.legend`.
struct Series {
  std::string name;
  std::vector<double> x, y;  // the same length; points that are not finite are left out
};
struct ChartOptions {
  std::string title, x_label, y_label;
  bool log2_x = false;  // x on a log-2 scale (x > 0), ticks at the points' x values
  double width = 960, height = 540;
};
// Plot::components is the number of series drawn, Plot::samples the most points of one.
Plot plot_series(const std::vector<Series>& series, const ChartOptions& options);

}  // namespace niff2::plot
