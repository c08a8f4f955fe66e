// niff2::plot: the SVG of a channel parses as XML (a strict little parser below), has one
// polyline per component, one key marker per key and component, tangent segments exactly where a
// HERMITE segment uses a key's differential, ticks and a legend; curves pass through the key
// markers and follow the reference sampling; ranges and errors.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "plot.hpp"
#include "reference/rules.hpp"

namespace niff2 {
namespace {

// ---- a strict minimal XML parser ----------------------------------------------------------

struct Element {
  std::string tag;
  std::map<std::string, std::string> attrs;
  std::string text;
  std::vector<Element> children;
};

class Xml {
 public:
  explicit Xml(const std::string& s) : s_(s) {}

  // The root element; throws std::runtime_error on anything not well-formed.
  Element parse() {
    skip_space();
    if (s_.compare(p_, 5, "<?xml") == 0) {
      p_ = s_.find("?>", p_);
      if (p_ == std::string::npos) fail("unterminated declaration");
      p_ += 2;
    }
    skip_misc();
    Element root = element();
    skip_misc();
    if (p_ != s_.size()) fail("content after the root element");
    return root;
  }

 private:
  [[noreturn]] void fail(const std::string& why) {
    throw std::runtime_error(why + " at offset " + std::to_string(p_));
  }
  void skip_space() {
    while (p_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[p_]))) ++p_;
  }
  void skip_misc() {
    for (;;) {
      skip_space();
      if (s_.compare(p_, 4, "<!--") != 0) return;
      const std::size_t e = s_.find("-->", p_ + 4);
      if (e == std::string::npos) fail("unterminated comment");
      if (s_.substr(p_ + 4, e - p_ - 4).find("--") != std::string::npos) fail("-- in comment");
      p_ = e + 3;
    }
  }
  std::string name() {
    const std::size_t start = p_;
    while (p_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[p_])) || s_[p_] == '-' ||
                              s_[p_] == '_' || s_[p_] == ':' || s_[p_] == '.'))
      ++p_;
    if (p_ == start) fail("expected a name");
    return s_.substr(start, p_ - start);
  }
  std::string decoded(std::size_t start, std::size_t end) {
    std::string out;
    for (std::size_t i = start; i < end; ++i) {
      if (s_[i] == '<') fail("'<' in text");
      if (s_[i] != '&') {
        out += s_[i];
        continue;
      }
      const std::size_t semi = s_.find(';', i);
      if (semi == std::string::npos || semi > end) fail("bad entity");
      const std::string ent = s_.substr(i, semi - i + 1);
      static const std::map<std::string, char> kEnt = {
          {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
      const auto it = kEnt.find(ent);
      if (it == kEnt.end()) fail("unknown entity " + ent);
      out += it->second;
      i = semi;
    }
    return out;
  }
  Element element() {
    if (p_ >= s_.size() || s_[p_] != '<') fail("expected '<'");
    ++p_;
    Element e;
    e.tag = name();
    for (;;) {
      skip_space();
      if (p_ >= s_.size()) fail("unterminated tag");
      if (s_.compare(p_, 2, "/>") == 0) {
        p_ += 2;
        return e;
      }
      if (s_[p_] == '>') {
        ++p_;
        break;
      }
      const std::string key = name();
      skip_space();
      if (p_ >= s_.size() || s_[p_] != '=') fail("expected '='");
      ++p_;
      skip_space();
      if (p_ >= s_.size() || s_[p_] != '"') fail("attribute value not quoted");
      const std::size_t end = s_.find('"', p_ + 1);
      if (end == std::string::npos) fail("unterminated attribute");
      if (e.attrs.count(key)) fail("duplicate attribute " + key);
      e.attrs[key] = decoded(p_ + 1, end);
      p_ = end + 1;
    }
    for (;;) {
      const std::size_t lt = s_.find('<', p_);
      if (lt == std::string::npos) fail("unterminated element " + e.tag);
      e.text += decoded(p_, lt);
      p_ = lt;
      if (s_.compare(p_, 4, "<!--") == 0) {
        skip_misc();
        continue;
      }
      if (s_.compare(p_, 2, "</") == 0) {
        p_ += 2;
        if (name() != e.tag) fail("mismatched end tag for " + e.tag);
        skip_space();
        if (p_ >= s_.size() || s_[p_] != '>') fail("expected '>'");
        ++p_;
        return e;
      }
      e.children.push_back(element());
    }
  }

  const std::string& s_;
  std::size_t p_ = 0;
};

void collect(const Element& e, const std::string& tag, const std::string& cls,
             std::vector<const Element*>& out) {
  if (e.tag == tag && (cls.empty() || (e.attrs.count("class") && e.attrs.at("class") == cls)))
    out.push_back(&e);
  for (const auto& c : e.children) collect(c, tag, cls, out);
}

std::vector<const Element*> all(const Element& root, const std::string& tag,
                                const std::string& cls = "") {
  std::vector<const Element*> out;
  collect(root, tag, cls, out);
  return out;
}

std::vector<std::pair<double, double>> polyline_points(const Element& e) {
  std::vector<std::pair<double, double>> pts;
  std::istringstream in(e.attrs.at("points"));
  std::string pair;
  while (in >> pair) {
    const auto comma = pair.find(',');
    pts.push_back({std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1))});
  }
  return pts;
}

// ---- the channel under test ----------------------------------------------------------------

// Translation keys at 0 (HERMITE), 10 (LINEAR), 20 (CONST), 30 (HERMITE), 40 (HERMITE, last).
AnimGroup make_group() {
  AnimGroup g;
  ChannelBlock b;
  auto key = [](u32 frame, u32 type, std::array<float, 3> v, std::array<float, 3> dv) {
    Vec3Key k;
    k.key = frame;
    k.interpolation = type;
    for (std::size_t i = 0; i < 3; ++i) {
      k.value[i] = v[i];
      k.differential[i] = dv[i];
    }
    return k;
  };
  b.translation = {key(0, interp::kHermite, {0, 1, -1}, {0.2f, 0, 0.1f}),
                   key(10, interp::kLinear, {2, 0, 0}, {0.1f, -0.1f, 0}),
                   key(20, interp::kConst, {1, 3, 0.5f}, {0, 0, 0}),
                   key(30, interp::kHermite, {-1, 2, 0}, {0, 0.3f, -0.2f}),
                   key(40, interp::kHermite, {0, 0, 0}, {0, 0, 0})};
  b.use_animation_channel = channel_bit(Channel::kTranslation);
  g.channels = b;
  return g;
}

TEST(PlotSvg, ParsesAsXmlWithOneCurvePerComponent) {
  const AnimGroup g = make_group();
  const plot::Plot p = plot::plot_channel(g, Channel::kTranslation, {});
  ASSERT_FALSE(p.svg.empty()) << p.error;
  Element root;
  ASSERT_NO_THROW(root = Xml(p.svg).parse()) << p.svg.substr(0, 400);
  EXPECT_EQ(root.tag, "svg");
  EXPECT_EQ(root.attrs.at("xmlns"), "http://www.w3.org/2000/svg");
  EXPECT_EQ(p.components, 3u);
  EXPECT_EQ(p.from, 0);
  EXPECT_EQ(p.to, 40);
  const auto curves = all(root, "polyline", "curve");
  ASSERT_EQ(curves.size(), 3u);
  EXPECT_EQ(curves[0]->attrs.at("data-component"), "x");
  EXPECT_EQ(curves[2]->attrs.at("data-component"), "z");
  EXPECT_EQ(polyline_points(*curves[0]).size(), p.samples);
  EXPECT_GE(p.samples, 200u);
  // 5 keys × 3 components.
  EXPECT_EQ(p.keys, 5u);
  EXPECT_EQ(all(root, "circle", "key").size(), 15u);
  // Tangents: key 0 (own HERMITE), key 10 (end of the HERMITE segment 0-10), key 30 (own),
  // key 40 (end of 30-40); not key 20 (CONST, after a LINEAR segment). 4 keys × 3.
  EXPECT_EQ(p.tangents, 12u);
  EXPECT_EQ(all(root, "line", "tangent").size(), 12u);
  EXPECT_GE(all(root, "line", "tick").size(), 8u);
  EXPECT_EQ(all(root, "line", "tick").size(), all(root, "text", "tick-label").size());
  ASSERT_EQ(all(root, "g", "legend").size(), 1u);
  const auto legend = all(*all(root, "g", "legend")[0], "text");
  ASSERT_GE(legend.size(), 3u);
  EXPECT_EQ(legend[0]->text, "x");
  EXPECT_EQ(legend[1]->text, "y");
  EXPECT_EQ(all(root, "text", "title")[0]->text, "AnimGroup: Translation");
  // Tick labels of the frame axis include the ends of the range.
  std::vector<std::string> labels;
  for (const auto* t : all(root, "text", "tick-label")) labels.push_back(t->text);
  EXPECT_NE(std::find(labels.begin(), labels.end(), "0"), labels.end());
  EXPECT_NE(std::find(labels.begin(), labels.end(), "40"), labels.end());
}

TEST(PlotSvg, CurvesPassThroughTheKeyMarkersAndFollowTheReferenceSampling) {
  const AnimGroup g = make_group();
  const plot::Plot p = plot::plot_channel(g, Channel::kTranslation, {});
  const Element root = Xml(p.svg).parse();
  const auto curves = all(root, "polyline", "curve");
  const auto keys = all(root, "circle", "key");
  for (std::size_t c = 0; c < 3; ++c) {
    const auto pts = polyline_points(*curves[c]);
    for (const auto* k : keys) {
      if (k->attrs.at("data-component") != curves[c]->attrs.at("data-component")) continue;
      const double cx = std::stod(k->attrs.at("cx")), cy = std::stod(k->attrs.at("cy"));
      bool found = false;
      for (const auto& [x, y] : pts) found |= std::abs(x - cx) < 0.011 && std::abs(y - cy) < 0.011;
      EXPECT_TRUE(found) << "component " << c << " key at frame " << k->attrs.at("data-frame");
    }
  }
  // Screen y is an affine function of value: check it against reference::sample_keys using
  // two keys to fix the map, then every point.
  const auto& tk = g.channels->translation;
  const auto pts = polyline_points(*curves[1]);  // y component
  const double x0 = pts.front().first, x1 = pts.back().first;
  // Key markers of component y at frames 10 (value 0) and 20 (value 3) fix the value → screen map.
  double y_at0 = 0, y_at3 = 0;
  for (const auto* k : keys)
    if (k->attrs.at("data-component") == "y") {
      if (k->attrs.at("data-frame") == "10") y_at0 = std::stod(k->attrs.at("cy"));
      if (k->attrs.at("data-frame") == "20") y_at3 = std::stod(k->attrs.at("cy"));
    }
  ASSERT_NE(y_at0, y_at3);
  for (const auto& [x, y] : pts) {
    const double frame = (x - x0) / (x1 - x0) * 40;
    const double value = (*reference::sample_keys(tk, frame))[1];
    const double want = y_at0 + (y_at3 - y_at0) * value / 3;
    // 0.01 px of coordinate rounding; at the CONST jump (frame 30) x alone cannot tell the side.
    if (std::abs(frame - 30) > 0.01) {
      EXPECT_NEAR(y, want, 0.03) << "frame " << frame;
    }
  }
}

TEST(PlotSvg, RangeRestrictsMarkersAndTangents) {
  const AnimGroup g = make_group();
  plot::PlotOptions o;
  o.from = 15;
  o.to = 35;
  const plot::Plot p = plot::plot_channel(g, Channel::kTranslation, o);
  ASSERT_FALSE(p.svg.empty()) << p.error;
  const Element root = Xml(p.svg).parse();
  EXPECT_EQ(p.keys, 2u);  // 20 and 30
  EXPECT_EQ(all(root, "circle", "key").size(), 6u);
  EXPECT_EQ(all(root, "line", "tangent").size(), 3u);  // key 30 only
  o.from = 35;
  o.to = 35;
  EXPECT_TRUE(plot::plot_channel(g, Channel::kTranslation, o).svg.empty());
}

TEST(PlotSvg, EveryChannelHasItsComponents) {
  AnimGroup g;
  ChannelBlock b;
  RotateAxisKey ra;
  ra.value = {Float32(0.f), Float32(0.f), Float32(1.f), Float32(0.5f)};
  b.rotate_axis = {ra};
  AngleKey a0, a1;
  a1.key = 5;
  a1.value[0] = 1.0f;
  b.rotate_x = {a0, a1};
  b.rotate_y = b.rotate_x;
  b.rotate_z = b.rotate_x;
  OrientationXYKey o;
  o.value = {Float32(1.f), Float32(0.f), Float32(0.f), Float32(0.f), Float32(1.f), Float32(0.f)};
  b.orientation_xy = {o};
  Vec3Key v;
  b.translation = b.unique_scale = b.classical_scale = {v};
  g.channels = b;
  for (int c = 0; c < kChannelCount; ++c) {
    const auto channel = static_cast<Channel>(c);
    ASSERT_EQ(channel_from_name(channel_name(channel)), channel);
    const plot::Plot p = plot::plot_channel(g, channel, {});
    ASSERT_FALSE(p.svg.empty()) << channel_name(channel) << ": " << p.error;
    const Element root = Xml(p.svg).parse();
    EXPECT_EQ(all(root, "polyline", "curve").size(), plot::component_names(channel).size());
    EXPECT_EQ(all(root, "circle", "key").size(), p.keys * p.components);
    EXPECT_EQ(all(root, "line", "tangent").size(), 0u);  // CONST keys only
  }
  EXPECT_EQ(plot::component_names(Channel::kOrientationXY).size(), 6u);
  EXPECT_EQ(plot::component_names(Channel::kRotateAxis).size(), 4u);
  EXPECT_FALSE(channel_from_name("Rotation"));
  // A single key: the range is one frame either side.
  const plot::Plot single = plot::plot_channel(g, Channel::kTranslation, {});
  EXPECT_EQ(single.from, -1);
  EXPECT_EQ(single.to, 1);
}

TEST(PlotSvg, MissingAndBrokenChannelsAreErrors) {
  AnimGroup g = make_group();
  const plot::Plot none = plot::plot_channel(g, Channel::kRotateX, {});
  EXPECT_TRUE(none.svg.empty());
  EXPECT_NE(none.error.find("no RotateX keys"), std::string::npos);
  g.channels->translation[2].key = 5;  // 0, 10, 5: not increasing
  const plot::Plot bad = plot::plot_channel(g, Channel::kTranslation, {});
  EXPECT_TRUE(bad.svg.empty());
  EXPECT_NE(bad.error.find("do not strictly increase"), std::string::npos);
  AnimGroup niff1;
  EXPECT_TRUE(plot::plot_channel(niff1, Channel::kTranslation, {}).svg.empty());
}

TEST(PlotSvg, TitlesAreEscaped) {
  const AnimGroup g = make_group();
  plot::PlotOptions o;
  o.title = "a<b & \"c\"";
  const plot::Plot p = plot::plot_channel(g, Channel::kTranslation, o);
  const Element root = Xml(p.svg).parse();
  EXPECT_EQ(all(root, "text", "title")[0]->text, "a<b & \"c\"");
}

// ---- plot_series (niff2 bench --plot) ----------------------------------------------------

TEST(PlotChart, OneLineAndAMarkerPerPointPerSeriesOnALog2Axis) {
  const std::vector<plot::Series> series{{"sse2", {16, 64, 256, 1024}, {31, 32, 31.5, 33}},
                                         {"avx512", {16, 64, 256, 1024}, {21, 22, 22.5, 80}}};
  plot::ChartOptions o;
  o.title = "crowd";
  o.x_label = "instances";
  o.y_label = "ns per node";
  o.log2_x = true;
  const plot::Plot p = plot::plot_series(series, o);
  ASSERT_FALSE(p.svg.empty()) << p.error;
  Element root;
  ASSERT_NO_THROW(root = Xml(p.svg).parse());
  EXPECT_EQ(p.components, 2u);
  EXPECT_EQ(p.samples, 4u);
  const auto lines = all(root, "polyline", "series");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[1]->attrs.at("data-series"), "avx512");
  const auto a = polyline_points(*lines[0]), b = polyline_points(*lines[1]);
  ASSERT_EQ(a.size(), 4u);
  // Log-2 axis: equal ratios of x are equal screen distances; y grows upwards from 0.
  EXPECT_NEAR(a[1].first - a[0].first, a[3].first - a[2].first, 0.02);
  EXPECT_LT(b[3].second, b[0].second);  // 80 is drawn above 21
  EXPECT_NEAR((b[0].second - b[3].second) / (80 - 21), (a[3].second - b[3].second) / (80 - 33),
              0.02);  // one linear y scale for every series
  EXPECT_EQ(all(root, "circle", "point").size(), 8u);
  std::vector<std::string> labels;
  for (const auto* t : all(root, "text", "tick-label")) labels.push_back(t->text);
  for (const char* x : {"16", "64", "256", "1024"})
    EXPECT_NE(std::find(labels.begin(), labels.end(), x), labels.end()) << x;
  EXPECT_NE(std::find(labels.begin(), labels.end(), "0"), labels.end());
  const auto legend = all(*all(root, "g", "legend")[0], "text");
  ASSERT_EQ(legend.size(), 2u);
  EXPECT_EQ(legend[0]->text, "sse2");
}

TEST(PlotChart, BadSeriesAreErrorsAndUnusablePointsAreLeftOut) {
  EXPECT_FALSE(plot::plot_series({{"a", {1, 2}, {1}}}, {}).error.empty());
  EXPECT_FALSE(plot::plot_series({}, {}).error.empty());
  plot::ChartOptions log;
  log.log2_x = true;
  EXPECT_FALSE(plot::plot_series({{"a", {0, -1}, {1, 2}}}, log).error.empty());
  const plot::Plot p = plot::plot_series({{"a", {1, 2, 4}, {1, NAN, 3}}}, log);
  ASSERT_FALSE(p.svg.empty());
  EXPECT_EQ(p.samples, 2u);
}

}  // namespace
}  // namespace niff2
