// SVG plot of a keyed channel (include/niff2/plot.hpp).
#include "plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "reference/rules.hpp"
#include "svg.hpp"

namespace niff2::plot {

std::vector<std::string> component_names(Channel channel) {
  switch (channel) {
    case Channel::kRotateAxis:
      return {"axis_x", "axis_y", "axis_z", "angle"};
    case Channel::kRotateX:
    case Channel::kRotateY:
    case Channel::kRotateZ:
      return {"angle"};
    case Channel::kOrientationXY:
      return {"x_axis_x", "x_axis_y", "x_axis_z", "y_axis_x", "y_axis_y", "y_axis_z"};
    case Channel::kTranslation:
    case Channel::kUniqueScale:
    case Channel::kClassicalScale:
      return {"x", "y", "z"};
  }
  return {};
}

namespace {

constexpr const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c",
                                   "#ff7f0e", "#9467bd", "#8c564b"};

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `target` ticks over range.
double nice_step(double range, int target) {
  const double raw = range / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  return (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * mag;
}

std::vector<double> ticks(double lo, double hi, double step) {
  std::vector<double> t;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9 && t.size() < 100;
       v += step)
    t.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  return t;
}

std::string tick_label(double v, double step) {
  const int decimals = std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 6);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  const std::string_view text(buf);
  if (text.find_first_not_of("-0.") == std::string_view::npos) return std::string(1, '0');
  return std::string(text);  // (never "-0.00")
}

const char* value_label(Channel channel) {
  switch (channel) {
    case Channel::kRotateAxis:
      return "axis components, angle (rad)";
    case Channel::kRotateX:
    case Channel::kRotateY:
    case Channel::kRotateZ:
      return "angle (rad)";
    case Channel::kOrientationXY:
      return "axis components";
    case Channel::kTranslation:
      return "translation";
    case Channel::kUniqueScale:
    case Channel::kClassicalScale:
      return "scale";
  }
  return "value";
}

// The plot area, and what the axes show: tick positions (screen) with their labels.
struct Frame {
  double width, height;
  double x0, x1, y0, y1;  // plot area
};
struct Tick {
  double at;
  std::string label;
};

// Background, title, grid, ticks, labels and the frame of the plot area, plus a clip path
// "plot-area" for what is drawn inside it.
void draw_axes(Svg& svg, const Frame& f, const std::string& title, const std::vector<Tick>& xt,
               const std::vector<Tick>& yt, const std::string& x_label,
               const std::string& y_label) {
  svg.open("defs");
  svg.open("clipPath", {{"id", "plot-area"}});
  svg.element("rect", {{"x", Svg::num(f.x0)},
                       {"y", Svg::num(f.y0)},
                       {"width", Svg::num(f.x1 - f.x0)},
                       {"height", Svg::num(f.y1 - f.y0)}});
  svg.close();
  svg.close();
  svg.element("rect", {{"width", "100%"}, {"height", "100%"}, {"fill", "white"}});
  svg.text_element(
      "text", {{"class", "title"}, {"x", Svg::num(f.x0)}, {"y", "26"}, {"font-size", "15"}}, title);
  svg.open("g", {{"class", "axes"}, {"stroke", "#333"}, {"stroke-width", "1"}});
  for (const Tick& t : xt) {
    const std::string x = Svg::num(t.at);
    svg.element("line", {{"class", "grid"},
                         {"x1", x},
                         {"y1", Svg::num(f.y0)},
                         {"x2", x},
                         {"y2", Svg::num(f.y1)},
                         {"stroke", "#e4e4e4"}});
    svg.element("line", {{"class", "tick"},
                         {"x1", x},
                         {"y1", Svg::num(f.y1)},
                         {"x2", x},
                         {"y2", Svg::num(f.y1 + 5)}});
    svg.text_element("text",
                     {{"class", "tick-label"},
                      {"x", x},
                      {"y", Svg::num(f.y1 + 19)},
                      {"text-anchor", "middle"},
                      {"stroke", "none"},
                      {"fill", "#333"}},
                     t.label);
  }
  for (const Tick& t : yt) {
    const std::string y = Svg::num(t.at);
    svg.element("line", {{"class", "grid"},
                         {"x1", Svg::num(f.x0)},
                         {"y1", y},
                         {"x2", Svg::num(f.x1)},
                         {"y2", y},
                         {"stroke", "#e4e4e4"}});
    svg.element("line", {{"class", "tick"},
                         {"x1", Svg::num(f.x0 - 5)},
                         {"y1", y},
                         {"x2", Svg::num(f.x0)},
                         {"y2", y}});
    svg.text_element("text",
                     {{"class", "tick-label"},
                      {"x", Svg::num(f.x0 - 8)},
                      {"y", Svg::num(t.at + 4)},
                      {"text-anchor", "end"},
                      {"stroke", "none"},
                      {"fill", "#333"}},
                     t.label);
  }
  svg.element("rect", {{"class", "frame"},
                       {"x", Svg::num(f.x0)},
                       {"y", Svg::num(f.y0)},
                       {"width", Svg::num(f.x1 - f.x0)},
                       {"height", Svg::num(f.y1 - f.y0)},
                       {"fill", "none"}});
  svg.text_element("text",
                   {{"class", "axis-label"},
                    {"x", Svg::num((f.x0 + f.x1) / 2)},
                    {"y", Svg::num(f.height - 14)},
                    {"text-anchor", "middle"},
                    {"stroke", "none"},
                    {"fill", "#333"}},
                   x_label);
  const std::string ylabel_y = Svg::num((f.y0 + f.y1) / 2);
  svg.text_element("text",
                   {{"class", "axis-label"},
                    {"x", "18"},
                    {"y", ylabel_y},
                    {"text-anchor", "middle"},
                    {"stroke", "none"},
                    {"fill", "#333"},
                    {"transform", "rotate(-90 18 " + ylabel_y + ")"}},
                   y_label);
  svg.close();
}

template <std::size_t N>
Plot plot_keys(const std::vector<Key<N>>& keys, Channel channel, const PlotOptions& o) {
  Plot plot;
  const std::string cname(channel_name(channel));
  if (keys.empty()) {
    plot.error = "the group has no " + cname + " keys";
    return plot;
  }
  if (!reference::keys_increasing(keys)) {
    plot.error = "the " + cname +
                 " keys do not strictly increase: the channel is absent "
                 "(SEMANTICS §1)";
    return plot;
  }
  double from = o.from.value_or(keys.front().key), to = o.to.value_or(keys.back().key);
  if (!o.from && !o.to && from == to) {
    from -= 1;
    to += 1;
  } else if (!o.from && from >= to) {
    from = to - 1;
  } else if (!o.to && to <= from) {
    to = from + 1;
  }
  if (!std::isfinite(from) || !std::isfinite(to) || !(from < to)) {
    plot.error = "the frame range must have from < to";
    return plot;
  }
  plot.from = from;
  plot.to = to;
  const std::vector<std::string> names = component_names(channel);
  plot.components = N;

  // Sample times: an even grid, plus each key time and the instant before it (so a CONST step
  // is drawn as a vertical jump).
  std::vector<double> times;
  const std::size_t grid =
      std::clamp<std::size_t>(static_cast<std::size_t>(std::ceil((to - from) * 8)) + 1, 200, 4000);
  for (std::size_t i = 0; i < grid; ++i)
    times.push_back(from + (to - from) * static_cast<double>(i) / static_cast<double>(grid - 1));
  for (const auto& k : keys) {
    const double t = k.key;
    if (t > from && t < to) {
      times.push_back(t);
      times.push_back(t - 1e-6 * std::max(1.0, std::abs(t)));
    }
  }
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  plot.samples = times.size();
  std::vector<std::array<double, N>> values;
  values.reserve(times.size());
  for (double t : times) values.push_back(*reference::sample_keys(keys, t));

  // Keys in range, and which of them carry a tangent a HERMITE segment uses.
  std::vector<std::size_t> in_range, with_tangent;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const double t = keys[i].key;
    if (t < from || t > to) continue;
    in_range.push_back(i);
    const bool out_used = keys[i].interpolation == interp::kHermite && i + 1 < keys.size();
    const bool in_used = i > 0 && keys[i - 1].interpolation == interp::kHermite;
    if (out_used || in_used) with_tangent.push_back(i);
  }
  plot.keys = in_range.size();
  plot.tangents = with_tangent.size() * N;

  double ymin = INFINITY, ymax = -INFINITY;
  for (const auto& v : values)
    for (double c : v)
      if (std::isfinite(c)) {
        ymin = std::min(ymin, c);
        ymax = std::max(ymax, c);
      }
  if (!(ymin <= ymax)) ymin = ymax = 0;
  if (ymax - ymin < 1e-12 * std::max(1.0, std::abs(ymax))) {
    const double pad = std::max(0.5, 0.1 * std::abs(ymax));
    ymin -= pad;
    ymax += pad;
  } else {
    const double pad = 0.05 * (ymax - ymin);
    ymin -= pad;
    ymax += pad;
  }

  const Frame f{o.width, o.height, 72, o.width - 150, 44, o.height - 52};
  const double x0 = f.x0, x1 = f.x1, y0 = f.y0, y1 = f.y1;
  auto X = [&](double t) { return x0 + (t - from) / (to - from) * (x1 - x0); };
  auto Y = [&](double v) {
    return y1 - (std::clamp(v, ymin - 10 * (ymax - ymin), ymax + 10 * (ymax - ymin)) - ymin) /
                    (ymax - ymin) * (y1 - y0);
  };

  Svg svg(f.width, f.height);
  svg.comment("niff2 plot: " + cname + ", frames " + Svg::num(from) + " to " + Svg::num(to));
  const double xstep = nice_step(to - from, 8), ystep = nice_step(ymax - ymin, 6);
  std::vector<Tick> xt, yt;
  for (double t : ticks(from, to, xstep)) xt.push_back({X(t), tick_label(t, xstep)});
  for (double v : ticks(ymin, ymax, ystep)) yt.push_back({Y(v), tick_label(v, ystep)});
  draw_axes(svg, f, o.title.empty() ? "AnimGroup: " + cname : o.title, xt, yt, "frame",
            value_label(channel));

  // Curves, tangents and keys, clipped to the plot area.
  svg.open("g", {{"class", "curves"},
                 {"clip-path", "url(#plot-area)"},
                 {"fill", "none"},
                 {"stroke-width", "1.6"}});
  for (std::size_t c = 0; c < N; ++c) {
    std::vector<double> xs, ys;
    xs.reserve(times.size());
    ys.reserve(times.size());
    for (std::size_t i = 0; i < times.size(); ++i) {
      xs.push_back(X(times[i]));
      ys.push_back(Y(values[i][c]));
    }
    svg.element("polyline", {{"class", "curve"},
                             {"data-component", names[c]},
                             {"stroke", kColors[c % 6]},
                             {"points", Svg::points(xs, ys)}});
  }
  svg.close();
  const double sx = (x1 - x0) / (to - from), sy = (y1 - y0) / (ymax - ymin), half = 30;
  // Wide translucent bands: a tangent lies on its curve at the key, so a thin line would vanish.
  svg.open("g", {{"class", "tangents"},
                 {"clip-path", "url(#plot-area)"},
                 {"stroke-width", "4"},
                 {"stroke-opacity", "0.45"},
                 {"stroke-linecap", "round"}});
  for (std::size_t i : with_tangent)
    for (std::size_t c = 0; c < N; ++c) {
      const double p = keys[i].value[c], v = keys[i].differential[c];
      double dx = sx, dy = -sy * v;  // screen direction of slope v (units per frame)
      const double len = std::hypot(dx, dy);
      if (!(len > 0) || !std::isfinite(len)) {
        dx = 1;
        dy = 0;
      } else {
        dx = dx / len * half;
        dy = dy / len * half;
      }
      const double kx = X(keys[i].key), ky = Y(p);
      svg.element("line", {{"class", "tangent"},
                           {"data-component", names[c]},
                           {"x1", Svg::num(kx - dx)},
                           {"y1", Svg::num(ky - dy)},
                           {"x2", Svg::num(kx + dx)},
                           {"y2", Svg::num(ky + dy)},
                           {"stroke", kColors[c % 6]}});
    }
  svg.close();
  svg.open("g", {{"class", "keys"}, {"stroke", "white"}, {"stroke-width", "1"}});
  for (std::size_t i : in_range)
    for (std::size_t c = 0; c < N; ++c)
      svg.element("circle", {{"class", "key"},
                             {"data-component", names[c]},
                             {"data-frame", std::to_string(keys[i].key)},
                             {"cx", Svg::num(X(keys[i].key))},
                             {"cy", Svg::num(Y(keys[i].value[c]))},
                             {"r", "3.5"},
                             {"fill", kColors[c % 6]}});
  svg.close();

  // Legend, right of the plot.
  const double lx = x1 + 16;
  svg.open("g", {{"class", "legend"}});
  double ly = y0 + 8;
  for (std::size_t c = 0; c < N; ++c, ly += 20) {
    svg.element("line", {{"class", "legend-swatch"},
                         {"x1", Svg::num(lx)},
                         {"y1", Svg::num(ly)},
                         {"x2", Svg::num(lx + 22)},
                         {"y2", Svg::num(ly)},
                         {"stroke", kColors[c % 6]},
                         {"stroke-width", "2"}});
    svg.text_element("text", {{"x", Svg::num(lx + 28)}, {"y", Svg::num(ly + 4)}}, names[c]);
  }
  ly += 8;
  svg.element("circle", {{"class", "legend-swatch"},
                         {"cx", Svg::num(lx + 11)},
                         {"cy", Svg::num(ly)},
                         {"r", "3.5"},
                         {"fill", "#555"}});
  svg.text_element("text", {{"x", Svg::num(lx + 28)}, {"y", Svg::num(ly + 4)}}, "key");
  ly += 20;
  svg.element("line", {{"class", "legend-swatch"},
                       {"x1", Svg::num(lx)},
                       {"y1", Svg::num(ly)},
                       {"x2", Svg::num(lx + 22)},
                       {"y2", Svg::num(ly)},
                       {"stroke", "#555"},
                       {"stroke-width", "4"},
                       {"stroke-opacity", "0.45"},
                       {"stroke-linecap", "round"}});
  svg.text_element("text", {{"x", Svg::num(lx + 28)}, {"y", Svg::num(ly + 4)}}, "tangent");
  svg.close();

  plot.svg = svg.finish();
  return plot;
}

}  // namespace

Plot plot_channel(const AnimGroup& group, Channel channel, const PlotOptions& options) {
  Plot empty;
  if (!group.channels) {
    empty.error = "the group has no NIFF 2.0 channel block";
    return empty;
  }
  const ChannelBlock& b = *group.channels;
  switch (channel) {
    case Channel::kRotateAxis:
      return plot_keys(b.rotate_axis, channel, options);
    case Channel::kRotateX:
      return plot_keys(b.rotate_x, channel, options);
    case Channel::kRotateY:
      return plot_keys(b.rotate_y, channel, options);
    case Channel::kRotateZ:
      return plot_keys(b.rotate_z, channel, options);
    case Channel::kOrientationXY:
      return plot_keys(b.orientation_xy, channel, options);
    case Channel::kTranslation:
      return plot_keys(b.translation, channel, options);
    case Channel::kUniqueScale:
      return plot_keys(b.unique_scale, channel, options);
    case Channel::kClassicalScale:
      return plot_keys(b.classical_scale, channel, options);
  }
  empty.error = "unknown channel";
  return empty;
}

Plot plot_series(const std::vector<Series>& series, const ChartOptions& o) {
  Plot plot;
  auto usable = [&](double x, double y) {
    return std::isfinite(x) && std::isfinite(y) && (!o.log2_x || x > 0);
  };
  double xmin = INFINITY, xmax = -INFINITY, ymax = 0;
  std::vector<double> xs_seen;
  for (const Series& s : series) {
    if (s.x.size() != s.y.size()) {
      plot.error = "series \"" + s.name + "\" has " + std::to_string(s.x.size()) + " x and " +
                   std::to_string(s.y.size()) + " y values";
      return plot;
    }
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!usable(s.x[i], s.y[i])) continue;
      xmin = std::min(xmin, s.x[i]);
      xmax = std::max(xmax, s.x[i]);
      ymax = std::max(ymax, s.y[i]);
      xs_seen.push_back(s.x[i]);
    }
  }
  if (xs_seen.empty()) {
    plot.error = "no point to plot";
    return plot;
  }
  auto scale_x = [&](double x) { return o.log2_x ? std::log2(x) : x; };
  double lo = scale_x(xmin), hi = scale_x(xmax);
  const double pad = hi > lo ? 0.06 * (hi - lo) : 0.5;
  lo -= pad;
  hi += pad;
  const double ytop = ymax > 0 ? ymax * 1.08 : 1;

  const Frame f{o.width, o.height, 80, o.width - 170, 44, o.height - 52};
  auto X = [&](double x) { return f.x0 + (scale_x(x) - lo) / (hi - lo) * (f.x1 - f.x0); };
  auto Y = [&](double y) { return f.y1 - std::clamp(y, 0.0, ytop) / ytop * (f.y1 - f.y0); };

  std::vector<Tick> xt, yt;
  if (o.log2_x) {
    std::sort(xs_seen.begin(), xs_seen.end());
    xs_seen.erase(std::unique(xs_seen.begin(), xs_seen.end()), xs_seen.end());
    const std::size_t stride = xs_seen.size() / 12 + 1;  // at most about 12 labels
    for (std::size_t i = 0; i < xs_seen.size(); i += stride) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", xs_seen[i]);
      xt.push_back({X(xs_seen[i]), buf});
    }
  } else {
    const double step = nice_step(hi - lo, 8);
    for (double x : ticks(lo, hi, step)) xt.push_back({X(x), tick_label(x, step)});
  }
  const double ystep = nice_step(ytop, 6);
  for (double y : ticks(0, ytop, ystep)) yt.push_back({Y(y), tick_label(y, ystep)});

  Svg svg(f.width, f.height);
  svg.comment("niff2 chart: " + o.title);
  draw_axes(svg, f, o.title, xt, yt, o.x_label, o.y_label);
  svg.open("g", {{"class", "series"}, {"clip-path", "url(#plot-area)"}, {"fill", "none"}});
  for (std::size_t si = 0; si < series.size(); ++si) {
    const Series& s = series[si];
    const char* color = kColors[si % 6];
    std::vector<double> px, py;
    for (std::size_t i = 0; i < s.x.size(); ++i)
      if (usable(s.x[i], s.y[i])) {
        px.push_back(X(s.x[i]));
        py.push_back(Y(s.y[i]));
      }
    plot.samples = std::max(plot.samples, px.size());
    svg.element("polyline", {{"class", "series"},
                             {"data-series", s.name},
                             {"stroke", color},
                             {"stroke-width", "2"},
                             {"points", Svg::points(px, py)}});
    for (std::size_t i = 0; i < s.x.size(); ++i)
      if (usable(s.x[i], s.y[i]))
        svg.element("circle", {{"class", "point"},
                               {"data-series", s.name},
                               {"data-x", Svg::num(s.x[i])},
                               {"data-y", Svg::num(s.y[i])},
                               {"cx", Svg::num(X(s.x[i]))},
                               {"cy", Svg::num(Y(s.y[i]))},
                               {"r", "3.5"},
                               {"fill", color}});
  }
  svg.close();
  svg.open("g", {{"class", "legend"}});
  double ly = f.y0 + 8;
  for (std::size_t si = 0; si < series.size(); ++si, ly += 20) {
    const double lx = f.x1 + 16;
    svg.element("line", {{"class", "legend-swatch"},
                         {"x1", Svg::num(lx)},
                         {"y1", Svg::num(ly)},
                         {"x2", Svg::num(lx + 22)},
                         {"y2", Svg::num(ly)},
                         {"stroke", kColors[si % 6]},
                         {"stroke-width", "2"}});
    svg.text_element("text", {{"x", Svg::num(lx + 28)}, {"y", Svg::num(ly + 4)}}, series[si].name);
  }
  svg.close();
  plot.components = series.size();
  plot.svg = svg.finish();
  return plot;
}

}  // namespace niff2::plot
