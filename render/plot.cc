#include "render/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/bitmap_font.h"
#include "render/png_writer.h"
#include "render/render_error.h"

namespace capsim::render {
namespace {

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kAxis{30, 30, 30};
constexpr Rgb kGrid{225, 225, 225};
constexpr Rgb kLegendFrame{160, 160, 160};

Rgb ToRgb(const Color& c) {
  auto byte = [](float v) {
    return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
  };
  return {byte(c.r), byte(c.g), byte(c.b)};
}

std::string Where(const PlotSpec& spec) { return "plot '" + spec.title + "': "; }

// A square brush of `thickness` pixels centred on (x, y).
void Stamp(Image* image, int x, int y, int thickness, Rgb color, int left, int top, int right,
           int bottom) {
  const int lo = -(thickness - 1) / 2;
  for (int dy = lo; dy < lo + thickness; ++dy) {
    for (int dx = lo; dx < lo + thickness; ++dx) {
      const int px = x + dx;
      const int py = y + dy;
      if (px >= left && px <= right && py >= top && py <= bottom) image->set(px, py, color);
    }
  }
}

// Liang-Barsky: clips segment a-b to the box, false if nothing is left.
bool ClipSegment(Eigen::Vector2d* a, Eigen::Vector2d* b, double x0, double y0, double x1,
                 double y1) {
  double t0 = 0.0;
  double t1 = 1.0;
  const Eigen::Vector2d d = *b - *a;
  const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
  const double q[4] = {a->x() - x0, x1 - a->x(), a->y() - y0, y1 - a->y()};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  const Eigen::Vector2d start = *a;
  *a = start + t0 * d;
  *b = start + t1 * d;
  return true;
}

// Bresenham between pixel centres; `phase` carries the dash pattern across segments.
void DrawSegment(Image* image, Eigen::Vector2d a, Eigen::Vector2d b, const PlotSeries& s,
                 const PlotLayout& l, int* phase) {
  // clipping in pixel space keeps huge outliers from looping over millions of off-image pixels
  if (!ClipSegment(&a, &b, l.left, l.top, l.right + 1.0, l.bottom + 1.0)) return;
  int x = static_cast<int>(std::floor(a.x()));
  int y = static_cast<int>(std::floor(a.y()));
  const int x_end = static_cast<int>(std::floor(b.x()));
  const int y_end = static_cast<int>(std::floor(b.y()));
  const int dx = std::abs(x_end - x);
  const int dy = -std::abs(y_end - y);
  const int sx = x < x_end ? 1 : -1;
  const int sy = y < y_end ? 1 : -1;
  int err = dx + dy;
  const Rgb color = ToRgb(s.color);
  while (true) {
    if (!s.dashed || (*phase % 13) < 8) {
      Stamp(image, x, y, s.thickness, color, l.left, l.top, l.right, l.bottom);
    }
    ++*phase;
    if (x == x_end && y == y_end) break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y += sy;
    }
  }
}

void HLine(Image* image, int x0, int x1, int y, Rgb c) {
  for (int x = x0; x <= x1; ++x) image->SetClipped(x, y, c);
}
void VLine(Image* image, int x, int y0, int y1, Rgb c) {
  for (int y = y0; y <= y1; ++y) image->SetClipped(x, y, c);
}

// Text turned 90 degrees counter-clockwise (reads bottom to top), its top-left corner at (x, y).
void DrawTextVertical(Image* image, int x, int y, const std::string& text, Rgb color, int scale) {
  const int length = TextWidth(text, scale);
  for (std::size_t i = 0; i < text.size(); ++i) {
    for (int row = 0; row < kGlyphHeight; ++row) {
      for (int col = 0; col < kGlyphWidth; ++col) {
        if (!GlyphPixel(text[i], col, row)) continue;
        // horizontal position along the text becomes height from the bottom
        const int along = static_cast<int>(i) * kGlyphAdvance * scale + col * scale;
        for (int d0 = 0; d0 < scale; ++d0) {
          for (int d1 = 0; d1 < scale; ++d1) {
            image->SetClipped(x + row * scale + d1, y + length - 1 - (along + d0), color);
          }
        }
      }
    }
  }
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
};

// Data range with a margin, widened around a constant signal so it still gets an axis.
void FitRange(const Range& data, double fixed_lo, double fixed_hi, double* lo, double* hi) {
  double a = data.lo;
  double b = data.hi;
  if (b - a <= 1e-12 * std::max(1.0, std::abs(a))) {
    const double half = std::max(1.0, std::abs(a)) * 0.5;
    a -= half;
    b += half;
  } else {
    const double margin = 0.04 * (b - a);
    a -= margin;
    b += margin;
  }
  *lo = std::isnan(fixed_lo) ? a : fixed_lo;
  *hi = std::isnan(fixed_hi) ? b : fixed_hi;
}

int MaxTickLabelWidth(const std::vector<double>& ticks, double step, int scale) {
  int width = 0;
  for (double t : ticks) width = std::max(width, TextWidth(FormatTick(t, step), scale));
  return width;
}

}  // namespace

double NiceTickStep(double lo, double hi, int target) {
  const double raw = (hi - lo) / std::max(target, 1);
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / decade;
  const double nice = r < 1.5 ? 1.0 : (r < 3.5 ? 2.0 : (r < 7.5 ? 5.0 : 10.0));
  return nice * decade;
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  const double step = NiceTickStep(lo, hi, target);
  // integer multiples avoid accumulating step round-off; 1e-9 step slack keeps end ticks that
  // round-off put a hair outside [lo, hi]
  const long first = static_cast<long>(std::ceil(lo / step - 1e-9));
  const long last = static_cast<long>(std::floor(hi / step + 1e-9));
  for (long k = first; k <= last; ++k) {
    double v = k * step;
    if (std::abs(v) < 1e-12 * step) v = 0.0;  // print "0", not "-0"
    ticks.push_back(v);
  }
  return ticks;
}

std::string FormatTick(double value, double step) {
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", std::min(decimals, 12), value == 0.0 ? 0.0 : value);
  return buf;
}

Eigen::Vector2d PlotLayout::ToPixel(double x, double y) const {
  const double u = left + (x - x_min) / (x_max - x_min) * (right + 1 - left);
  const double v = bottom + 1 - (y - y_min) / (y_max - y_min) * (bottom + 1 - top);
  return {u, v};
}

PlotLayout CalcPlotLayout(const PlotSpec& spec) {
  const std::string where = Where(spec);
  ValidateResolution(spec.width, spec.height, where + "resolution");
  if (spec.text_scale < 1 || spec.text_scale > 8) {
    throw RenderError(where + "text_scale: expected 1 .. 8, got " +
                      std::to_string(spec.text_scale));
  }
  if (spec.series.empty()) throw RenderError(where + "expected at least one series");
  Range xr;
  Range yr;
  for (std::size_t i = 0; i < spec.series.size(); ++i) {
    const PlotSeries& s = spec.series[i];
    const std::string name = where + "series[" + std::to_string(i) + "] '" + s.label + "': ";
    if (s.x.size() != s.y.size()) {
      throw RenderError(name + "expected x and y of the same size, got " +
                        std::to_string(s.x.size()) + " and " + std::to_string(s.y.size()));
    }
    if (s.thickness < 1 || s.thickness > 16) {
      throw RenderError(name + "thickness: expected 1 .. 16 pixels");
    }
    bool any = false;
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      if (std::isfinite(s.x[k]) && std::isfinite(s.y[k])) {
        xr.Add(s.x[k]);
        yr.Add(s.y[k]);
        any = true;
      }
    }
    if (!any) throw RenderError(name + "expected at least one finite point");
  }
  auto check_fixed = [&](double lo, double hi, const char* axis) {
    const bool lo_set = !std::isnan(lo);
    const bool hi_set = !std::isnan(hi);
    if ((lo_set && !std::isfinite(lo)) || (hi_set && !std::isfinite(hi)) ||
        (lo_set && hi_set && !(lo < hi))) {
      throw RenderError(where + axis + " range: expected finite min < max");
    }
  };
  check_fixed(spec.x_min, spec.x_max, "x");
  check_fixed(spec.y_min, spec.y_max, "y");

  PlotLayout l;
  FitRange(xr, spec.x_min, spec.x_max, &l.x_min, &l.x_max);
  FitRange(yr, spec.y_min, spec.y_max, &l.y_min, &l.y_max);
  if (!(l.x_min < l.x_max) || !(l.y_min < l.y_max)) {
    throw RenderError(where + "a fixed range leaves no data span: expected min < max");
  }

  // margins from the text sizes: title above, x ticks and label below, y ticks and label left
  const int s = spec.text_scale;
  const int line = TextHeight(s) + 3 * s;
  const double y_step = NiceTickStep(l.y_min, l.y_max);
  const int y_tick_width = MaxTickLabelWidth(NiceTicks(l.y_min, l.y_max), y_step, s);
  l.left = 2 * s + (spec.y_label.empty() ? 0 : line) + y_tick_width + 6 * s;
  l.top = (spec.title.empty() ? 4 * s : line + 4 * s);
  l.right = spec.width - 1 - 8 * s - TextWidth("0", s);  // room for the last x tick label's half
  l.bottom = spec.height - 1 - (line + 4 * s) - (spec.x_label.empty() ? 0 : line);
  if (l.right - l.left < 20 || l.bottom - l.top < 20) {
    throw RenderError(where + "resolution: " + std::to_string(spec.width) + "x" +
                      std::to_string(spec.height) + " leaves no room for the plot area");
  }
  if (spec.equal_axes) {
    // widen the axis with fewer data units per pixel about its centre
    const double ux = (l.x_max - l.x_min) / (l.right + 1 - l.left);
    const double uy = (l.y_max - l.y_min) / (l.bottom + 1 - l.top);
    if (ux > uy) {
      const double c = 0.5 * (l.y_min + l.y_max);
      const double half = 0.5 * ux * (l.bottom + 1 - l.top);
      l.y_min = c - half;
      l.y_max = c + half;
    } else {
      const double c = 0.5 * (l.x_min + l.x_max);
      const double half = 0.5 * uy * (l.right + 1 - l.left);
      l.x_min = c - half;
      l.x_max = c + half;
    }
  }
  return l;
}

Image DrawPlot(const PlotSpec& spec) {
  const PlotLayout l = CalcPlotLayout(spec);
  const int s = spec.text_scale;
  Image image(spec.width, spec.height, kWhite);

  const std::vector<double> x_ticks = NiceTicks(l.x_min, l.x_max);
  const std::vector<double> y_ticks = NiceTicks(l.y_min, l.y_max);
  const double x_step = NiceTickStep(l.x_min, l.x_max);
  const double y_step = NiceTickStep(l.y_min, l.y_max);

  // grid first, so data and axes draw over it
  for (double t : x_ticks) {
    VLine(&image, static_cast<int>(std::floor(l.ToPixel(t, 0).x())), l.top, l.bottom, kGrid);
  }
  for (double t : y_ticks) {
    HLine(&image, l.left, l.right, static_cast<int>(std::floor(l.ToPixel(0, t).y())), kGrid);
  }

  for (const PlotSeries& series : spec.series) {
    int phase = 0;
    bool have_previous = false;
    Eigen::Vector2d previous;
    for (std::size_t k = 0; k < series.x.size(); ++k) {
      if (!std::isfinite(series.x[k]) || !std::isfinite(series.y[k])) {
        have_previous = false;  // a gap in the data is a gap in the line
        continue;
      }
      const Eigen::Vector2d p = l.ToPixel(series.x[k], series.y[k]);
      if (have_previous) {
        DrawSegment(&image, previous, p, series, l, &phase);
      } else {
        DrawSegment(&image, p, p, series, l, &phase);
      }
      previous = p;
      have_previous = true;
    }
  }

  // axes box and ticks
  HLine(&image, l.left, l.right, l.bottom, kAxis);
  HLine(&image, l.left, l.right, l.top, kAxis);
  VLine(&image, l.left, l.top, l.bottom, kAxis);
  VLine(&image, l.right, l.top, l.bottom, kAxis);
  const int tick = 3 * s;
  for (double t : x_ticks) {
    const int u = static_cast<int>(std::floor(l.ToPixel(t, 0).x()));
    VLine(&image, u, l.bottom - tick, l.bottom + tick, kAxis);
    const std::string label = FormatTick(t, x_step);
    DrawText(&image, u - TextWidth(label, s) / 2, l.bottom + tick + 2 * s, label, kAxis, s);
  }
  for (double t : y_ticks) {
    const int v = static_cast<int>(std::floor(l.ToPixel(0, t).y()));
    HLine(&image, l.left - tick, l.left + tick, v, kAxis);
    const std::string label = FormatTick(t, y_step);
    DrawText(&image, l.left - tick - 2 * s - TextWidth(label, s), v - TextHeight(s) / 2, label,
             kAxis, s);
  }
  const int line = TextHeight(s) + 3 * s;
  if (!spec.title.empty()) {
    DrawText(&image, (l.left + l.right - TextWidth(spec.title, s)) / 2, 2 * s, spec.title, kAxis,
             s);
  }
  if (!spec.x_label.empty()) {
    DrawText(&image, (l.left + l.right - TextWidth(spec.x_label, s)) / 2,
             l.bottom + tick + 2 * s + line, spec.x_label, kAxis, s);
  }
  if (!spec.y_label.empty()) {
    DrawTextVertical(&image, 2 * s, (l.top + l.bottom - TextWidth(spec.y_label, s)) / 2,
                     spec.y_label, kAxis, s);
  }

  // legend in the corner of the plot area that hides the fewest data pixels (top-right first on a
  // tie): a line swatch and the label per series
  int entries = 0;
  int label_width = 0;
  for (const PlotSeries& series : spec.series) {
    if (series.label.empty()) continue;
    ++entries;
    label_width = std::max(label_width, TextWidth(series.label, s));
  }
  if (entries > 0) {
    const int swatch = 12 * s;
    const int pad = 3 * s;
    const int box_w = pad + swatch + pad + label_width + pad;
    const int box_h = pad + entries * line;
    auto hidden = [&](int x_left, int y_top) {
      int n = 0;
      for (int y = std::max(y_top, 0); y <= std::min(y_top + box_h, spec.height - 1); ++y)
        for (int x = std::max(x_left, 0); x <= std::min(x_left + box_w, spec.width - 1); ++x) {
          const Rgb c = image.at(x, y);
          n += !(c == kWhite) && !(c == kGrid);
        }
      return n;
    };
    const int corners[4][2] = {{l.right - 4 * s - box_w, l.top + 4 * s},
                               {l.left + 4 * s, l.top + 4 * s},
                               {l.right - 4 * s - box_w, l.bottom - 4 * s - box_h},
                               {l.left + 4 * s, l.bottom - 4 * s - box_h}};
    int best = 0, best_hidden = hidden(corners[0][0], corners[0][1]);
    for (int c = 1; c < 4; ++c) {
      const int h = hidden(corners[c][0], corners[c][1]);
      if (h < best_hidden) best = c, best_hidden = h;
    }
    const int x0 = corners[best][0];
    const int y0 = corners[best][1];
    for (int y = y0; y <= y0 + box_h; ++y) HLine(&image, x0, x0 + box_w, y, kWhite);
    HLine(&image, x0, x0 + box_w, y0, kLegendFrame);
    HLine(&image, x0, x0 + box_w, y0 + box_h, kLegendFrame);
    VLine(&image, x0, y0, y0 + box_h, kLegendFrame);
    VLine(&image, x0 + box_w, y0, y0 + box_h, kLegendFrame);
    int row = 0;
    for (const PlotSeries& series : spec.series) {
      if (series.label.empty()) continue;
      const int y_text = y0 + pad + row * line;
      const int y_mid = y_text + TextHeight(s) / 2;
      int phase = 0;
      PlotLayout whole = l;  // the swatch is drawn unclipped by the plot area's data clip
      whole.left = 0;
      whole.top = 0;
      whole.right = spec.width - 1;
      whole.bottom = spec.height - 1;
      DrawSegment(&image, Eigen::Vector2d(x0 + pad + 0.5, y_mid + 0.5),
                  Eigen::Vector2d(x0 + pad + swatch - 0.5, y_mid + 0.5), series, whole, &phase);
      DrawText(&image, x0 + pad + swatch + pad, y_text, series.label, kAxis, s);
      ++row;
    }
  }
  return image;
}

void WritePlotPng(const PlotSpec& spec, const std::string& path) { WritePng(DrawPlot(spec), path); }

}  // namespace capsim::render
