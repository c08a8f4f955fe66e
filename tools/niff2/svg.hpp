// A small SVG writer: nested elements with escaped attributes and text, numbers in a fixed short
// form, one element per line. Plain text out; no DOM.
//
//   Svg svg(960, 540);
//   svg.open("g", {{"class", "curves"}});
//   svg.element("polyline", {{"points", Svg::points(xs, ys)}, {"stroke", "#1f77b4"}});
//   svg.close();
//   std::string text = svg.finish();
#pragma once

#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace niff2::plot {

class Svg {
 public:
  using Attributes = std::vector<std::pair<std::string, std::string>>;

  Svg(double width, double height);

  void open(std::string_view tag, const Attributes& attributes = {});  // <tag ...>
  void close();                                                        // </tag>
  void element(std::string_view tag, const Attributes& attributes);    // <tag .../>
  void text_element(std::string_view tag, const Attributes& attributes, std::string_view text);
  void comment(std::string_view text);
  // Closes every open element and the root; the writer is then spent.
  std::string finish();

  static std::string num(double v);  // "12.5", "-3", at most 2 decimals, no "-0"
  static std::string points(const std::vector<double>& xs, const std::vector<double>& ys);
  static std::string escape(std::string_view text);

 private:
  void indent();
  void start_tag(std::string_view tag, const Attributes& attributes);  // "<tag a=..." (open)
  std::string out_;
  std::vector<std::string> open_;
};

}  // namespace niff2::plot
