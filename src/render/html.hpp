#pragma once
/// \file
/// The pieces of `tricept-unc report`'s page: HTML escaping and tables, and plots written as
/// inline SVG (heat maps with a colour bar, range bars, bars, a machine drawing's primitives),
/// all with axes, units and selectable text. No JavaScript, no external resource.

#include <string>
#include <string_view>
#include <vector>

namespace tricept::app::html {

/// Text for HTML (&, <, >, " escaped).
std::string escape(std::string_view text);

/// A number as printf's `fmt` ("%.4f"), with a true minus sign for negatives.
std::string num(double value, const char* fmt);

/// A table: header cells, rows of cells (HTML already escaped or built), a caption.
struct Table {
  std::string caption;
  std::vector<std::string> head;
  std::vector<std::vector<std::string>> rows;
};
/// Tables of more rows than this are folded (<details>) under their caption.
inline constexpr std::size_t kFoldRows = 40;
std::string table(const Table& t);

/// Values on the cells of a regular grid: value[j * u.size() + i] at (u[i], v[j]); NaN where there
/// is none. Drawn with a colour bar (viridis) and axes.
struct HeatMap {
  std::string title, u_label, v_label, unit;
  std::vector<double> u, v, value;
  double scale = 1.0;  ///< multiplies the values for the colour bar's labels (e.g. 1e3: mm -> um)
};
std::string svg_heatmap(const HeatMap& map, int width = 300, int height = 270);

/// Horizontal bars from lo to hi on [0, axis_max], one a row, with a marker at `mark` (none when
/// negative) and a value label.
struct RangeBar {
  std::string label;
  double lo = 0.0, hi = 0.0, mark = -1.0;
  std::string note;
};
std::string svg_range_bars(const std::vector<RangeBar>& bars, const std::string& axis_label, double axis_max,
                           const std::string& title);

/// Viridis' colour at t in [0, 1] (clamped) as "#rrggbb": dark purple at 0, yellow at 1.
std::string viridis(double t);

/// A polyline/markers canvas in model coordinates [x0, x1] x [y0, y1] (y up), with axes labels.
class Canvas {
 public:
  /// `to_scale`: equal scales on both axes (a drawing; the narrower range widened), else each axis
  /// its own range (a chart of two quantities).
  Canvas(double x0, double x1, double y0, double y1, int width, int height, std::string x_label, std::string y_label,
         std::string title, bool to_scale = true);
  /// A line under the x axis's label, outside the plot (a legend), in a canvas 16 px taller.
  void caption(const std::string& text) { caption_ = text; }
  void line(double xa, double ya, double xb, double yb, const char* colour, double width = 1.5, bool dashed = false);
  void circle(double x, double y, double r_px, const char* fill, const char* stroke = "none");
  void rect(double xa, double ya, double xb, double yb, const char* stroke, const char* fill = "none");
  void text(double x, double y, const std::string& text, const char* anchor = "start", int size = 11);
  std::string svg() const;

 private:
  double px(double x) const;
  double py(double y) const;
  double x0_, x1_, y0_, y1_;
  int width_, height_;
  std::string x_label_, y_label_, title_, body_, caption_;
};

}  // namespace tricept::app::html
