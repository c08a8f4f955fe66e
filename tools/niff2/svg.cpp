// The SVG writer (svg.hpp).
#include "svg.hpp"

#include <cmath>
#include <cstdio>

namespace niff2::plot {

Svg::Svg(double width, double height) {
  out_ = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  open("svg", {{"xmlns", "http://www.w3.org/2000/svg"},
               {"width", num(width)},
               {"height", num(height)},
               {"viewBox", "0 0 " + num(width) + " " + num(height)},
               {"font-family", "sans-serif"},
               {"font-size", "12"}});
}

std::string Svg::num(double v) {
  if (!std::isfinite(v)) return "0";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  std::string s = buf;
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  if (s == "-0") s = "0";
  return s;
}

std::string Svg::points(const std::vector<double>& xs, const std::vector<double>& ys) {
  std::string s;
  for (std::size_t i = 0; i < xs.size() && i < ys.size(); ++i) {
    if (i) s += ' ';
    s += num(xs[i]) + "," + num(ys[i]);
  }
  return s;
}

std::string Svg::escape(std::string_view text) {
  std::string s;
  s.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        s += "&amp;";
        break;
      case '<':
        s += "&lt;";
        break;
      case '>':
        s += "&gt;";
        break;
      case '"':
        s += "&quot;";
        break;
      case '\'':
        s += "&apos;";
        break;
      default:
        // XML 1.0 forbids most control characters, and bytes from a file need not be UTF-8:
        // keep printable ASCII only.
        const auto u = static_cast<unsigned char>(c);
        s += (u < 0x20 && c != '\t' && c != '\n') || u >= 0x7f ? '?' : c;
    }
  }
  return s;
}

void Svg::indent() {
  out_.append(2 * open_.size(), ' ');
}

void Svg::start_tag(std::string_view tag, const Attributes& attributes) {
  indent();
  out_ += '<';
  out_ += tag;
  for (const auto& [k, v] : attributes) {
    out_ += ' ';
    out_ += k;
    out_ += "=\"";
    out_ += escape(v);
    out_ += '"';
  }
}

void Svg::open(std::string_view tag, const Attributes& attributes) {
  start_tag(tag, attributes);
  out_ += ">\n";
  open_.emplace_back(tag);
}

void Svg::close() {
  if (open_.empty()) return;
  const std::string tag = open_.back();
  open_.pop_back();
  indent();
  out_ += "</";
  out_ += tag;
  out_ += ">\n";
}

void Svg::element(std::string_view tag, const Attributes& attributes) {
  start_tag(tag, attributes);
  out_ += "/>\n";
}

void Svg::text_element(std::string_view tag, const Attributes& attributes, std::string_view text) {
  start_tag(tag, attributes);
  out_ += '>';
  out_ += escape(text);
  out_ += "</";
  out_ += tag;
  out_ += ">\n";
}

void Svg::comment(std::string_view text) {
  std::string t(text);
  for (std::size_t p; (p = t.find("--")) != std::string::npos;) t.replace(p, 2, "- -");
  indent();
  out_ += "<!-- ";
  out_ += t;
  out_ += " -->\n";
}

std::string Svg::finish() {
  while (!open_.empty()) close();
  return std::move(out_);
}

}  // namespace niff2::plot
