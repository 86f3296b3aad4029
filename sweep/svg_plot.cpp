#include "sweep/svg_plot.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace hilemu::sweep {

namespace {

std::string fixed(double value, int decimals = 1) {
  char text[64];
  const auto result = std::to_chars(text, text + sizeof text, value, std::chars_format::fixed, decimals);
  std::string out{text, result.ptr};
  if (out == "-0.0" || out == "-0") out = out.substr(1);
  return out;
}

std::string label_number(double value) {
  char text[64];
  const auto result = std::to_chars(text, text + sizeof text, value, std::chars_format::general, 4);
  return {text, result.ptr};
}

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<') {
      out += "&lt;";
    } else if (c == '>') {
      out += "&gt;";
    } else if (c == '&') {
      out += "&amp;";
    } else {
      out += c;
    }
  }
  return out;
}

// Round tick positions covering [low, high].
std::vector<double> ticks(double low, double high) {
  const double span = high - low;
  const double raw = span / 5.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double factor : {1.0, 2.0, 5.0, 10.0}) {
    step = factor * magnitude;
    if (span / step <= 6.0) break;
  }
  std::vector<double> out;
  for (double tick = std::ceil(low / step) * step; tick <= high + step * 1e-9; tick += step) {
    out.push_back(std::abs(tick) < step * 1e-9 ? 0.0 : tick);
  }
  return out;
}

void widen(double& low, double& high) {
  if (!(high > low)) {
    const double pad = low == 0.0 ? 1.0 : std::abs(low) * 0.05;
    low -= pad;
    high += pad;
  } else {
    const double pad = (high - low) * 0.05;
    low -= pad;
    high += pad;
  }
}

constexpr double width = 640.0;
constexpr double height = 400.0;

std::string header(const std::string& title, double total_width = width) {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + fixed(total_width, 0) + "\" height=\"" +
         fixed(height, 0) + "\" viewBox=\"0 0 " + fixed(total_width, 0) + " " + fixed(height, 0) +
         "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
         "<text x=\"" +
         fixed(total_width / 2.0) + "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">" + escape(title) +
         "</text>\n";
}

}  // namespace

std::string scatter_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                        std::vector<Point> points) {
  points.erase(std::remove_if(points.begin(), points.end(),
                              [](const Point& p) { return !std::isfinite(p.x) || !std::isfinite(p.y); }),
               points.end());
  std::stable_sort(points.begin(), points.end(), [](const Point& a, const Point& b) { return a.x < b.x; });
  const double left = 80.0, right = width - 20.0, top = 40.0, bottom = height - 60.0;
  std::string svg = header(title);
  if (points.empty()) return svg + "<text x=\"320\" y=\"200\" text-anchor=\"middle\">no finite values</text>\n</svg>\n";
  double x_low = points.front().x, x_high = points.back().x;
  double y_low = points.front().y, y_high = y_low;
  for (const Point& p : points) {
    y_low = std::min(y_low, p.y);
    y_high = std::max(y_high, p.y);
  }
  widen(x_low, x_high);
  widen(y_low, y_high);
  const auto sx = [&](double x) { return left + (x - x_low) / (x_high - x_low) * (right - left); };
  const auto sy = [&](double y) { return bottom - (y - y_low) / (y_high - y_low) * (bottom - top); };
  svg += "<rect x=\"" + fixed(left) + "\" y=\"" + fixed(top) + "\" width=\"" + fixed(right - left) + "\" height=\"" +
         fixed(bottom - top) + "\" fill=\"none\" stroke=\"black\"/>\n";
  for (double tick : ticks(x_low, x_high)) {
    svg += "<line x1=\"" + fixed(sx(tick)) + "\" y1=\"" + fixed(bottom) + "\" x2=\"" + fixed(sx(tick)) + "\" y2=\"" +
           fixed(bottom + 5.0) + "\" stroke=\"black\"/><text x=\"" + fixed(sx(tick)) + "\" y=\"" +
           fixed(bottom + 18.0) + "\" text-anchor=\"middle\">" + label_number(tick) + "</text>\n";
  }
  for (double tick : ticks(y_low, y_high)) {
    svg += "<line x1=\"" + fixed(left - 5.0) + "\" y1=\"" + fixed(sy(tick)) + "\" x2=\"" + fixed(left) + "\" y2=\"" +
           fixed(sy(tick)) + "\" stroke=\"black\"/><text x=\"" + fixed(left - 8.0) + "\" y=\"" + fixed(sy(tick) + 4.0) +
           "\" text-anchor=\"end\">" + label_number(tick) + "</text>\n";
  }
  svg += "<text x=\"" + fixed((left + right) / 2.0) + "\" y=\"" + fixed(height - 20.0) + "\" text-anchor=\"middle\">" +
         escape(x_label) + "</text>\n";
  svg += "<text transform=\"translate(16 " + fixed((top + bottom) / 2.0) + ") rotate(-90)\" text-anchor=\"middle\">" +
         escape(y_label) + "</text>\n";
  std::string line;
  for (const Point& p : points) line += (line.empty() ? "" : " ") + fixed(sx(p.x)) + "," + fixed(sy(p.y));
  svg += "<polyline points=\"" + line + "\" fill=\"none\" stroke=\"#1f77b4\"/>\n";
  for (const Point& p : points) {
    svg += "<circle cx=\"" + fixed(sx(p.x)) + "\" cy=\"" + fixed(sy(p.y)) + "\" r=\"3\" fill=\"#1f77b4\"/>\n";
  }
  return svg + "</svg>\n";
}

std::string tornado_svg(const std::string& title, std::vector<TornadoBar> bars) {
  const auto swing = [](const TornadoBar& bar) {
    double largest = 0.0;
    for (double change : bar.changes) {
      if (std::isfinite(change)) largest = std::max(largest, std::abs(change));
    }
    return largest;
  };
  std::stable_sort(bars.begin(), bars.end(),
                   [&](const TornadoBar& a, const TornadoBar& b) { return swing(a) > swing(b); });
  double extent = 0.0;
  for (const TornadoBar& bar : bars) extent = std::max(extent, swing(bar));
  if (!(extent > 0.0)) extent = 1.0;
  extent *= 1.1;
  // Room for the longest label (about 7 px a character at 12 px sans-serif), then 420 px of bars.
  std::size_t longest = 0;
  for (const TornadoBar& bar : bars) longest = std::max(longest, bar.label.size());
  const double left = std::max(120.0, 7.0 * static_cast<double>(longest) + 16.0);
  const double total_width = left + 450.0;
  const double right = total_width - 30.0, top = 40.0, bottom = height - 60.0;
  const double zero = (left + right) / 2.0;
  const auto sx = [&](double change) { return zero + change / extent * (right - left) / 2.0; };
  std::string svg = header(title, total_width);
  const double row = bars.empty() ? 1.0 : (bottom - top) / static_cast<double>(bars.size());
  double largest_level = 0.0;
  for (const TornadoBar& bar : bars) {
    for (double level : bar.levels) largest_level = std::max(largest_level, std::abs(level));
  }
  for (std::size_t r = 0; r < bars.size(); ++r) {
    const TornadoBar& bar = bars[r];
    const double middle = top + row * (static_cast<double>(r) + 0.5);
    svg += "<text x=\"" + fixed(left - 8.0) + "\" y=\"" + fixed(middle + 4.0) + "\" text-anchor=\"end\">" +
           escape(bar.label) + "</text>\n";
    // Larger perturbations first (behind, lighter), then the smaller ones over them.
    std::vector<std::size_t> order(bar.levels.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return std::abs(bar.levels[a]) > std::abs(bar.levels[b]); });
    for (std::size_t i : order) {
      const double change = bar.changes[i];
      if (!std::isfinite(change)) continue;
      const double x0 = std::min(sx(0.0), sx(change));
      const double x1 = std::max(sx(0.0), sx(change));
      const bool light = std::abs(bar.levels[i]) >= largest_level && order.size() > 2;
      const std::string colour =
          bar.levels[i] < 0.0 ? (light ? "#9ecae1" : "#3182bd") : (light ? "#fdae6b" : "#e6550d");
      svg += "<rect x=\"" + fixed(x0) + "\" y=\"" + fixed(middle - row * 0.35) + "\" width=\"" + fixed(x1 - x0) +
             "\" height=\"" + fixed(row * 0.7) + "\" fill=\"" + colour + "\"/>\n";
    }
  }
  svg += "<line x1=\"" + fixed(zero) + "\" y1=\"" + fixed(top) + "\" x2=\"" + fixed(zero) + "\" y2=\"" + fixed(bottom) +
         "\" stroke=\"black\"/>\n";
  svg += "<line x1=\"" + fixed(left) + "\" y1=\"" + fixed(bottom) + "\" x2=\"" + fixed(right) + "\" y2=\"" +
         fixed(bottom) + "\" stroke=\"black\"/>\n";
  for (double tick : ticks(-extent, extent)) {
    svg += "<line x1=\"" + fixed(sx(tick)) + "\" y1=\"" + fixed(bottom) + "\" x2=\"" + fixed(sx(tick)) + "\" y2=\"" +
           fixed(bottom + 5.0) + "\" stroke=\"black\"/><text x=\"" + fixed(sx(tick)) + "\" y=\"" +
           fixed(bottom + 18.0) + "\" text-anchor=\"middle\">" + label_number(tick) + "</text>\n";
  }
  svg += "<text x=\"" + fixed(total_width / 2.0) + "\" y=\"" + fixed(height - 20.0) +
         "\" text-anchor=\"middle\">change from the base case, % (blue: parameter decreased, orange: increased; "
         "lighter: the larger step)</text>\n";
  return svg + "</svg>\n";
}

}  // namespace hilemu::sweep
