#include "render/html.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

namespace tricept::app::html {
namespace {

std::string printf_string(const char* fmt, double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, fmt, v);
  return buffer;
}

/// A coordinate for SVG (one decimal).
std::string c(double v) { return printf_string("%.1f", v); }


/// About `n` round tick values over [a, b].
std::vector<double> ticks(double a, double b, double n = 5.0) {
  std::vector<double> out;
  if (!(b > a)) return {a};
  const double raw = (b - a) / n;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / mag;
  const double step = (r < 1.5 ? 1.0 : r < 3.5 ? 2.0 : r < 7.5 ? 5.0 : 10.0) * mag;
  for (double t = std::ceil(a / step) * step; t <= b + 1e-9 * step; t += step) out.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  return out;
}

std::string tick_label(double v) { return num(v, "%g"); }

}  // namespace

/// Viridis, by its 9 anchors (matplotlib's), linearly between them; t in [0, 1].
std::string viridis(double t) {
  static const std::array<std::array<int, 3>, 9> anchors = {{{68, 1, 84}, {71, 44, 122}, {59, 81, 139}, {44, 113, 142},
                                                             {33, 144, 141}, {39, 173, 129}, {92, 200, 99},
                                                             {170, 220, 50}, {253, 231, 37}}};
  t = std::clamp(t, 0.0, 1.0) * 8.0;
  const int i = std::min(7, static_cast<int>(t));
  const double f = t - i;
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x",
                static_cast<int>(std::lround(anchors[i][0] + f * (anchors[i + 1][0] - anchors[i][0]))),
                static_cast<int>(std::lround(anchors[i][1] + f * (anchors[i + 1][1] - anchors[i][1]))),
                static_cast<int>(std::lround(anchors[i][2] + f * (anchors[i + 1][2] - anchors[i][2]))));
  return buffer;
}

std::string escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += ch;
    }
  }
  return out;
}

std::string num(double value, const char* fmt) {
  std::string s = printf_string(fmt, value + 0.0);
  if (!s.empty() && s[0] == '-') s = "\u2212" + s.substr(1);
  return s;
}

namespace {
std::string plain_table(const Table& t);
}  // namespace

std::string table(const Table& t) {
  // A long table (a calibrated config's 465 correlations) folded under its caption, so that the
  // sections after it are not pages away.
  if (t.rows.size() > kFoldRows) {
    Table inner = t;
    inner.caption.clear();
    return "<details><summary>" + (t.caption.empty() ? std::string("Table") : t.caption) + " (" + std::to_string(t.rows.size()) +
           " rows)</summary>" + plain_table(inner) + "</details>\n";
  }
  return plain_table(t);
}

namespace {
std::string plain_table(const Table& t) {
  std::string s = "<table>";
  if (!t.caption.empty()) s += "<caption>" + t.caption + "</caption>";
  if (!t.head.empty()) {
    s += "<thead><tr>";
    for (const std::string& h : t.head) s += "<th>" + h + "</th>";
    s += "</tr></thead>";
  }
  s += "<tbody>";
  for (const auto& row : t.rows) {
    s += "<tr>";
    for (const std::string& cell : row) s += "<td>" + cell + "</td>";
    s += "</tr>";
  }
  return s + "</tbody></table>\n";
}
}  // namespace

std::string svg_heatmap(const HeatMap& m, int width, int height) {
  const double left = 52, right = 78, top = 26, bottom = 40;
  const double w = width - left - right, h = height - top - bottom;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : m.value)
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"" + std::to_string(width) + "\" height=\"" +
                  std::to_string(height) + "\" viewBox=\"0 0 " + std::to_string(width) + " " + std::to_string(height) +
                  "\" role=\"img\"><title>" + escape(m.title) + "</title>";
  s += "<text x=\"" + c(left + w / 2) + "\" y=\"16\" text-anchor=\"middle\" class=\"t\">" + escape(m.title) + "</text>";
  const std::size_t nu = m.u.size(), nv = m.v.size();
  if (nu == 0 || nv == 0 || !std::isfinite(lo)) return s + "<text x=\"20\" y=\"60\">no data</text></svg>";
  const double u0 = m.u.front(), u1 = m.u.back(), v0 = m.v.front(), v1 = m.v.back();
  const double du = nu > 1 ? (u1 - u0) / static_cast<double>(nu - 1) : 1.0;
  const double dv = nv > 1 ? (v1 - v0) / static_cast<double>(nv - 1) : 1.0;
  const auto X = [&](double u) { return left + (u - (u0 - du / 2)) / (u1 - u0 + du) * w; };
  const auto Y = [&](double v) { return top + h - (v - (v0 - dv / 2)) / (v1 - v0 + dv) * h; };
  const double cw = w / static_cast<double>(nu), ch = h / static_cast<double>(nv);
  for (std::size_t j = 0; j < nv; ++j)
    for (std::size_t i = 0; i < nu; ++i) {
      const double v = m.value[j * nu + i];
      if (!std::isfinite(v)) continue;
      s += "<rect x=\"" + c(X(m.u[i]) - cw / 2) + "\" y=\"" + c(Y(m.v[j]) - ch / 2) + "\" width=\"" + c(cw + 0.6) +
           "\" height=\"" + c(ch + 0.6) + "\" fill=\"" + viridis(hi > lo ? (v - lo) / (hi - lo) : 0.5) + "\"/>";
    }
  s += "<rect x=\"" + c(left) + "\" y=\"" + c(top) + "\" width=\"" + c(w) + "\" height=\"" + c(h) + "\" class=\"frame\"/>";
  for (double t : ticks(u0, u1, 3.5))
    s += "<line x1=\"" + c(X(t)) + "\" y1=\"" + c(top + h) + "\" x2=\"" + c(X(t)) + "\" y2=\"" + c(top + h + 4) +
         "\" class=\"ax\"/><text x=\"" + c(X(t)) + "\" y=\"" + c(top + h + 15) + "\" text-anchor=\"middle\">" + tick_label(t) + "</text>";
  for (double t : ticks(v0, v1, 4.0))
    s += "<line x1=\"" + c(left - 4) + "\" y1=\"" + c(Y(t)) + "\" x2=\"" + c(left) + "\" y2=\"" + c(Y(t)) +
         "\" class=\"ax\"/><text x=\"" + c(left - 6) + "\" y=\"" + c(Y(t) + 4) + "\" text-anchor=\"end\">" + tick_label(t) + "</text>";
  s += "<text x=\"" + c(left + w / 2) + "\" y=\"" + c(height - 6.0) + "\" text-anchor=\"middle\">" + escape(m.u_label) + "</text>";
  s += "<text transform=\"translate(12," + c(top + h / 2) + ") rotate(-90)\" text-anchor=\"middle\">" + escape(m.v_label) + "</text>";
  // The colour bar, with its own ticks in the scaled unit.
  const double bx = left + w + 12, bw = 12;
  for (int k = 0; k < 40; ++k)
    s += "<rect x=\"" + c(bx) + "\" y=\"" + c(top + h - (k + 1) * h / 40) + "\" width=\"" + c(bw) + "\" height=\"" + c(h / 40 + 0.6) +
         "\" fill=\"" + viridis((k + 0.5) / 40) + "\"/>";
  s += "<rect x=\"" + c(bx) + "\" y=\"" + c(top) + "\" width=\"" + c(bw) + "\" height=\"" + c(h) + "\" class=\"frame\"/>";
  const double slo = lo * m.scale, shi = hi * m.scale;
  for (double t : ticks(slo, shi, 4.0)) {
    const double y = top + h - (shi > slo ? (t - slo) / (shi - slo) : 0.5) * h;
    s += "<text x=\"" + c(bx + bw + 3) + "\" y=\"" + c(y + 4) + "\">" + tick_label(t) + "</text>";
  }
  s += "<text transform=\"translate(" + c(width - 4.0) + "," + c(top + h / 2) + ") rotate(-90)\" text-anchor=\"middle\">" +
       escape(m.unit) + "</text>";
  return s + "</svg>";
}

std::string svg_range_bars(const std::vector<RangeBar>& bars, const std::string& axis_label, double axis_max,
                           const std::string& title) {
  const double left = 150, right = 150, top = 28, row = 18, bottom = 38;
  const int width = 640;
  const double w = width - left - right;
  const double height = top + row * static_cast<double>(bars.size()) + bottom;
  const auto X = [&](double v) { return left + std::clamp(v / axis_max, 0.0, 1.0) * w; };
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"" + std::to_string(width) + "\" height=\"" +
                  c(height) + "\" viewBox=\"0 0 " + std::to_string(width) + " " + c(height) + "\" role=\"img\"><title>" +
                  escape(title) + "</title>";
  s += "<text x=\"" + c(left + w / 2) + "\" y=\"16\" text-anchor=\"middle\" class=\"t\">" + escape(title) + "</text>";
  for (std::size_t k = 0; k < bars.size(); ++k) {
    const RangeBar& b = bars[k];
    const double y = top + row * static_cast<double>(k);
    s += "<text x=\"" + c(left - 6) + "\" y=\"" + c(y + 12) + "\" text-anchor=\"end\">" + escape(b.label) + "</text>";
    s += "<rect x=\"" + c(X(b.lo)) + "\" y=\"" + c(y + 3) + "\" width=\"" + c(std::max(1.5, X(b.hi) - X(b.lo))) +
         "\" height=\"12\" class=\"bar\"/>";
    if (b.mark >= 0.0) s += "<rect x=\"" + c(X(b.mark) - 1) + "\" y=\"" + c(y + 1) + "\" width=\"2\" height=\"16\" class=\"mark\"/>";
    s += "<text x=\"" + c(left + w + 6) + "\" y=\"" + c(y + 12) + "\">" + escape(b.note) + "</text>";
  }
  const double y_axis = top + row * static_cast<double>(bars.size());
  s += "<line x1=\"" + c(left) + "\" y1=\"" + c(y_axis) + "\" x2=\"" + c(left + w) + "\" y2=\"" + c(y_axis) + "\" class=\"ax\"/>";
  for (double t : ticks(0.0, axis_max))
    s += "<line x1=\"" + c(X(t)) + "\" y1=\"" + c(y_axis) + "\" x2=\"" + c(X(t)) + "\" y2=\"" + c(y_axis + 4) +
         "\" class=\"ax\"/><text x=\"" + c(X(t)) + "\" y=\"" + c(y_axis + 15) + "\" text-anchor=\"middle\">" + tick_label(t) + "</text>";
  s += "<text x=\"" + c(left + w / 2) + "\" y=\"" + c(height - 6) + "\" text-anchor=\"middle\">" + escape(axis_label) + "</text>";
  return s + "</svg>";
}

Canvas::Canvas(double x0, double x1, double y0, double y1, int width, int height, std::string x_label, std::string y_label,
               std::string title, bool to_scale)
    : x0_(x0), x1_(x1), y0_(y0), y1_(y1), width_(width), height_(height), x_label_(std::move(x_label)),
      y_label_(std::move(y_label)), title_(std::move(title)) {
  if (!to_scale) return;
  // Equal scales on both axes (a drawing to scale): widen the narrower range.
  const double sx = (x1_ - x0_) / (width_ - 70.0), sy = (y1_ - y0_) / (height_ - 66.0);
  if (sx > sy) {
    const double mid = 0.5 * (y0_ + y1_), half = 0.5 * sx * (height_ - 66.0);
    y0_ = mid - half, y1_ = mid + half;
  } else {
    const double mid = 0.5 * (x0_ + x1_), half = 0.5 * sy * (width_ - 70.0);
    x0_ = mid - half, x1_ = mid + half;
  }
}

double Canvas::px(double x) const { return 52.0 + (x - x0_) / (x1_ - x0_) * (width_ - 70.0); }
double Canvas::py(double y) const { return 26.0 + (1.0 - (y - y0_) / (y1_ - y0_)) * (height_ - 66.0); }

void Canvas::line(double xa, double ya, double xb, double yb, const char* colour, double width, bool dashed) {
  body_ += "<line x1=\"" + c(px(xa)) + "\" y1=\"" + c(py(ya)) + "\" x2=\"" + c(px(xb)) + "\" y2=\"" + c(py(yb)) + "\" stroke=\"" +
           colour + "\" stroke-width=\"" + c(width) + "\"" + (dashed ? " stroke-dasharray=\"5 3\"" : "") + "/>";
}

void Canvas::circle(double x, double y, double r, const char* fill, const char* stroke) {
  body_ += "<circle cx=\"" + c(px(x)) + "\" cy=\"" + c(py(y)) + "\" r=\"" + c(r) + "\" fill=\"" + fill + "\" stroke=\"" + stroke + "\"/>";
}

void Canvas::rect(double xa, double ya, double xb, double yb, const char* stroke, const char* fill) {
  body_ += "<rect x=\"" + c(std::min(px(xa), px(xb))) + "\" y=\"" + c(std::min(py(ya), py(yb))) + "\" width=\"" +
           c(std::abs(px(xb) - px(xa))) + "\" height=\"" + c(std::abs(py(yb) - py(ya))) + "\" fill=\"" + fill + "\" stroke=\"" +
           stroke + "\" stroke-width=\"1.2\"/>";
}

void Canvas::text(double x, double y, const std::string& t, const char* anchor, int size) {
  body_ += "<text x=\"" + c(px(x)) + "\" y=\"" + c(py(y)) + "\" text-anchor=\"" + anchor + "\" font-size=\"" + std::to_string(size) +
           "\">" + escape(t) + "</text>";
}

std::string Canvas::svg() const {
  const double w = width_ - 70.0, h = height_ - 66.0;
  const int total = height_ + (caption_.empty() ? 0 : 16);
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"" + std::to_string(width_) + "\" height=\"" +
                  std::to_string(total) + "\" viewBox=\"0 0 " + std::to_string(width_) + " " + std::to_string(total) +
                  "\" role=\"img\"><title>" + escape(title_) + "</title>";
  s += "<text x=\"" + c(52 + w / 2) + "\" y=\"16\" text-anchor=\"middle\" class=\"t\">" + escape(title_) + "</text>";
  s += "<rect x=\"52\" y=\"26\" width=\"" + c(w) + "\" height=\"" + c(h) + "\" class=\"frame\"/>";
  for (double t : ticks(x0_, x1_))
    s += "<text x=\"" + c(px(t)) + "\" y=\"" + c(26 + h + 15) + "\" text-anchor=\"middle\">" + tick_label(t) + "</text>";
  for (double t : ticks(y0_, y1_))
    s += "<text x=\"46\" y=\"" + c(py(t) + 4) + "\" text-anchor=\"end\">" + tick_label(t) + "</text>";
  s += "<text x=\"" + c(52 + w / 2) + "\" y=\"" + c(height_ - 6.0) + "\" text-anchor=\"middle\">" + escape(x_label_) + "</text>";
  s += "<text transform=\"translate(12," + c(26 + h / 2) + ") rotate(-90)\" text-anchor=\"middle\">" + escape(y_label_) + "</text>";
  if (!caption_.empty())
    s += "<text x=\"" + c(52 + w / 2) + "\" y=\"" + c(total - 4.0) + "\" text-anchor=\"middle\">" + escape(caption_) + "</text>";
  return s + body_ + "</svg>";
}

}  // namespace tricept::app::html
