#include "apps/eval/plot_png.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "sensors/atomic_file.h"
#include "sensors/io/png_codec.h"

namespace tofslam::plot {
namespace {

// Page geometry (pixels): margins around the data area.
constexpr int kLeftPx = 110, kRightPx = 40, kTopPx = 76, kBottomPx = 84;
constexpr int kShift = 4;  // cv::line fixed-point bits: sub-pixel positions for smooth AA lines
constexpr double kOne = 1 << kShift;
constexpr double kTickSpacingPx = 115.0;  // about one tick per this many pixels

const cv::Scalar kWhite(255, 255, 255), kText(40, 40, 40), kAxis(90, 90, 90), kGrid(228, 228, 228),
    kLegendBorder(190, 190, 190);
const int kFont = cv::FONT_HERSHEY_SIMPLEX, kTitleFont = cv::FONT_HERSHEY_DUPLEX;

cv::Scalar Bgr(const std::array<uint8_t, 3>& rgb) { return cv::Scalar(rgb[2], rgb[1], rgb[0]); }

// 1, 2 or 5 x 10^k, close to raw.
double NiceStep(double raw) {
  if (!(raw > 0.0) || !std::isfinite(raw)) return 1.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double nice = norm < 1.5 ? 1.0 : norm < 3.0 ? 2.0 : norm < 7.0 ? 5.0 : 10.0;
  return nice * mag;
}

std::string TickLabel(double v, double step) {
  if (std::abs(v) < step * 1e-6) v = 0.0;  // no "-0"
  char buf[48];
  if (std::abs(v) >= 1e6 || (step < 1e-4 && v != 0.0)) {
    std::snprintf(buf, sizeof(buf), "%.3g", v);
  } else {
    const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  }
  return buf;
}

std::vector<double> Ticks(double lo, double hi, double step) {
  std::vector<double> t;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + step * 1e-9; k += 1.0) {
    t.push_back(k * step);
    if (t.size() > 200) break;
  }
  return t;
}

void PutText(cv::Mat& img, const std::string& text, cv::Point org, double scale,
             const cv::Scalar& color, int thickness = 1, int font = kFont) {
  cv::putText(img, text, org, font, scale, color, thickness, cv::LINE_AA);
}

cv::Size TextSize(const std::string& text, double scale, int thickness = 1, int font = kFont) {
  int baseline = 0;
  return cv::getTextSize(text, font, scale, thickness, &baseline);
}

// Text centred horizontally on x with its baseline at y.
void PutCentred(cv::Mat& img, const std::string& text, int x, int y, double scale,
                const cv::Scalar& color, int thickness = 1, int font = kFont) {
  PutText(img, text, cv::Point(x - TextSize(text, scale, thickness, font).width / 2, y), scale,
          color, thickness, font);
}

// Vertical text (reading bottom to top) centred on (x_centre, y_centre).
void PutVertical(cv::Mat& img, const std::string& text, int x_centre, int y_centre, double scale) {
  if (text.empty()) return;
  const cv::Size size = TextSize(text, scale);
  cv::Mat strip(size.height + 12, size.width + 4, CV_8UC3, kWhite);
  PutText(strip, text, cv::Point(2, size.height + 4), scale, kText);
  cv::Mat rotated;
  cv::rotate(strip, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int x0 = std::clamp(x_centre - rotated.cols / 2, 0, img.cols - rotated.cols);
  const int y0 = std::clamp(y_centre - rotated.rows / 2, 0, img.rows - rotated.rows);
  rotated.copyTo(img(cv::Rect(x0, y0, rotated.cols, rotated.rows)));
}

cv::Point Fixed(const std::array<double, 2>& p) {
  return cv::Point(static_cast<int>(std::lround(p[0] * kOne)),
                   static_cast<int>(std::lround(p[1] * kOne)));
}

// Anti-aliased segment in sub-pixel coordinates, clipped to `clip` (pixels).
void Segment(cv::Mat& img, std::array<double, 2> a, std::array<double, 2> b, const cv::Rect& clip,
             const cv::Scalar& color, int thickness) {
  cv::Point pa = Fixed(a), pb = Fixed(b);
  const cv::Rect clip_fixed(clip.x << kShift, clip.y << kShift, clip.width << kShift,
                            clip.height << kShift);
  if (!cv::clipLine(clip_fixed, pa, pb)) return;
  cv::line(img, pa, pb, color, thickness, cv::LINE_AA, kShift);
}

// A polyline in pixels; dashed lines alternate 14 px drawn, 9 px gap along the arc length.
void Polyline(cv::Mat& img, const std::vector<std::array<double, 2>>& pts, const cv::Rect& clip,
              const cv::Scalar& color, int thickness, bool dashed) {
  constexpr double kDashPx = 14.0, kGapPx = 9.0;
  double phase = 0.0;  // position within the current dash+gap period
  for (size_t k = 1; k < pts.size(); ++k) {
    const auto& a = pts[k - 1];
    const auto& b = pts[k];
    if (!std::isfinite(a[0]) || !std::isfinite(a[1]) || !std::isfinite(b[0]) ||
        !std::isfinite(b[1])) {
      continue;
    }
    if (!dashed) {
      Segment(img, a, b, clip, color, thickness);
      continue;
    }
    const double len = std::hypot(b[0] - a[0], b[1] - a[1]);
    double s = 0.0;
    while (s < len) {
      const bool on = phase < kDashPx;
      const double left = on ? kDashPx - phase : kDashPx + kGapPx - phase;
      const double step = std::min(left, len - s);
      if (on) {
        const double t0 = s / len, t1 = (s + step) / len;
        Segment(img, {a[0] + t0 * (b[0] - a[0]), a[1] + t0 * (b[1] - a[1])},
                {a[0] + t1 * (b[0] - a[0]), a[1] + t1 * (b[1] - a[1])}, clip, color, thickness);
      }
      s += step;
      phase = std::fmod(phase + step, kDashPx + kGapPx);
    }
  }
}

void DrawTitleAndFrame(cv::Mat& img, const std::string& title, const cv::Rect& area) {
  double scale = 0.95;  // shrink long titles to the page width
  while (scale > 0.5 && TextSize(title, scale, 1, kTitleFont).width > img.cols - 40) scale -= 0.05;
  PutCentred(img, title, img.cols / 2, 46, scale, kText, 1, kTitleFont);
  cv::rectangle(img, area, kAxis, 1, cv::LINE_8);
}

// Legend entries (name, colour, dashed, as a bar swatch?) in a box at one of the data area's
// corners: the corner covering the fewest data pixels.
struct LegendEntry {
  std::string name;
  cv::Scalar color;
  bool dashed = false;
  bool swatch = false;
};

void DrawLegend(cv::Mat& img, const cv::Rect& area, const std::vector<LegendEntry>& entries,
                const std::vector<std::array<double, 2>>& occupied_px) {
  if (entries.empty()) return;
  constexpr double kScale = 0.55;
  constexpr int kRowPx = 26, kSamplePx = 36, kPadPx = 10;
  int text_w = 0;
  for (const auto& e : entries) text_w = std::max(text_w, TextSize(e.name, kScale).width);
  const int w = kPadPx * 3 + kSamplePx + text_w;
  const int h = kPadPx * 2 + kRowPx * static_cast<int>(entries.size()) - 6;
  const int m = 12;  // inset from the axes
  const std::array<cv::Rect, 4> corners = {
      cv::Rect(area.x + area.width - w - m, area.y + m, w, h),  // top right first
      cv::Rect(area.x + m, area.y + m, w, h),
      cv::Rect(area.x + area.width - w - m, area.y + area.height - h - m, w, h),
      cv::Rect(area.x + m, area.y + area.height - h - m, w, h)};
  size_t best = 0, best_count = std::numeric_limits<size_t>::max();
  for (size_t c = 0; c < corners.size(); ++c) {
    size_t count = 0;
    for (const auto& p : occupied_px) {
      if (corners[c].contains(cv::Point(static_cast<int>(p[0]), static_cast<int>(p[1])))) ++count;
    }
    if (count < best_count) {
      best = c;
      best_count = count;
    }
  }
  const cv::Rect box = corners[best];
  cv::rectangle(img, box, kWhite, cv::FILLED);
  cv::rectangle(img, box, kLegendBorder, 1);
  for (size_t k = 0; k < entries.size(); ++k) {
    const int y = box.y + kPadPx + 9 + kRowPx * static_cast<int>(k);
    const int x0 = box.x + kPadPx;
    if (entries[k].swatch) {
      cv::rectangle(img, cv::Rect(x0 + 6, y - 8, kSamplePx - 12, 16), entries[k].color, cv::FILLED);
    } else {
      Polyline(img, {{double(x0), double(y)}, {double(x0 + kSamplePx), double(y)}}, box,
               entries[k].color, 3, entries[k].dashed);
    }
    PutText(img, entries[k].name, cv::Point(x0 + kSamplePx + kPadPx, y + 6), kScale, kText);
  }
}

void WritePng(const std::string& path, const cv::Mat& bgr) {
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  const std::vector<unsigned char> buf = EncodePng(rgb.data, rgb.cols, rgb.rows, 3, 8);
  WriteFileAtomic(path, std::string(buf.begin(), buf.end()));
}

cv::Rect DataArea() {
  return cv::Rect(kLeftPx, kTopPx, kPlotWidthPx - kLeftPx - kRightPx,
                  kPlotHeightPx - kTopPx - kBottomPx);
}

// Ticks, numbers and grid for one axis of the data area.
void DrawXAxis(cv::Mat& img, const PlotLayout& L, bool grid) {
  for (double t : Ticks(L.x_min, L.x_max, L.x_tick)) {
    const int x = static_cast<int>(std::lround(L.ToPixel(t, L.y_min)[0]));
    if (grid) cv::line(img, {x, L.top_px}, {x, L.top_px + L.height_px}, kGrid, 1);
    cv::line(img, {x, L.top_px + L.height_px}, {x, L.top_px + L.height_px + 6}, kAxis, 1);
    PutCentred(img, TickLabel(t, L.x_tick), x, L.top_px + L.height_px + 26, 0.5, kText);
  }
}

void DrawYAxis(cv::Mat& img, const PlotLayout& L) {
  for (double t : Ticks(L.y_min, L.y_max, L.y_tick)) {
    const int y = static_cast<int>(std::lround(L.ToPixel(L.x_min, t)[1]));
    cv::line(img, {L.left_px, y}, {L.left_px + L.width_px, y}, kGrid, 1);
    cv::line(img, {L.left_px - 6, y}, {L.left_px, y}, kAxis, 1);
    const std::string label = TickLabel(t, L.y_tick);
    PutText(img, label, {L.left_px - 10 - TextSize(label, 0.5).width, y + 6}, 0.5, kText);
  }
}

void CheckSeries(const std::vector<Series>& series) {
  for (const Series& s : series) {
    if (s.x.size() != s.y.size()) {
      throw std::invalid_argument("plot series '" + s.name + "': x and y differ in length");
    }
  }
}

}  // namespace

std::array<uint8_t, 3> PaletteColor(size_t k) {
  static const std::array<std::array<uint8_t, 3>, 8> kPalette = {{{0, 114, 178},
                                                                  {213, 94, 0},
                                                                  {0, 158, 115},
                                                                  {204, 121, 167},
                                                                  {230, 159, 0},
                                                                  {86, 180, 233},
                                                                  {0, 0, 0},
                                                                  {240, 228, 66}}};
  return kPalette[k % kPalette.size()];
}

std::array<double, 2> PlotLayout::ToPixel(double x, double y) const {
  return {left_px + (x - x_min) / (x_max - x_min) * width_px,
          top_px + (y_max - y) / (y_max - y_min) * height_px};
}

PlotLayout ComputeLinePlotLayout(const std::vector<Series>& series, bool equal_axes) {
  PlotLayout L;
  const cv::Rect area = DataArea();
  L.left_px = area.x;
  L.top_px = area.y;
  L.width_px = area.width;
  L.height_px = area.height;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const Series& s : series) {
    for (size_t k = 0; k < std::min(s.x.size(), s.y.size()); ++k) {
      if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) continue;
      x0 = std::min(x0, s.x[k]);
      x1 = std::max(x1, s.x[k]);
      y0 = std::min(y0, s.y[k]);
      y1 = std::max(y1, s.y[k]);
    }
  }
  if (!(x0 <= x1)) x0 = 0.0, x1 = 1.0;
  if (!(y0 <= y1)) y0 = 0.0, y1 = 1.0;
  // A flat range gets a width of its own magnitude (or 1).
  auto widen = [](double& lo, double& hi) {
    if (hi - lo <= 1e-12 * std::max(1.0, std::abs(hi))) {
      const double half = std::max(0.5 * std::abs(hi), 0.5);
      lo -= half;
      hi += half;
    }
  };
  widen(x0, x1);
  widen(y0, y1);
  const double pad_x = 0.04 * (x1 - x0), pad_y = 0.04 * (y1 - y0);
  x0 -= pad_x, x1 += pad_x, y0 -= pad_y, y1 += pad_y;
  if (equal_axes) {
    // Same metres per pixel on both axes: stretch the range of the axis that would be denser.
    const double m_per_px = std::max((x1 - x0) / L.width_px, (y1 - y0) / L.height_px);
    const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
    x0 = cx - 0.5 * m_per_px * L.width_px;
    x1 = cx + 0.5 * m_per_px * L.width_px;
    y0 = cy - 0.5 * m_per_px * L.height_px;
    y1 = cy + 0.5 * m_per_px * L.height_px;
  }
  L.x_min = x0, L.x_max = x1, L.y_min = y0, L.y_max = y1;
  L.x_tick = NiceStep((x1 - x0) / (L.width_px / kTickSpacingPx));
  L.y_tick = NiceStep((y1 - y0) / (L.height_px / kTickSpacingPx));
  if (equal_axes) L.x_tick = L.y_tick = std::max(L.x_tick, L.y_tick);
  return L;
}

void LinePlotPng(const std::string& path, const std::string& title, const std::string& x_label,
                 const std::string& y_label, const std::vector<Series>& series, bool equal_axes) {
  CheckSeries(series);
  const PlotLayout L = ComputeLinePlotLayout(series, equal_axes);
  const cv::Rect area(L.left_px, L.top_px, L.width_px, L.height_px);
  cv::Mat img(kPlotHeightPx, kPlotWidthPx, CV_8UC3, kWhite);
  DrawXAxis(img, L, true);
  DrawYAxis(img, L);

  std::vector<LegendEntry> legend;
  std::vector<std::array<double, 2>> occupied;
  for (const Series& s : series) {
    std::vector<std::array<double, 2>> px;
    px.reserve(s.x.size());
    for (size_t k = 0; k < s.x.size(); ++k) {
      px.push_back(std::isfinite(s.x[k]) && std::isfinite(s.y[k])
                       ? L.ToPixel(s.x[k], s.y[k])
                       : std::array<double, 2>{NAN, NAN});
      if (std::isfinite(px.back()[0])) occupied.push_back(px.back());
    }
    const cv::Scalar color = Bgr(s.rgb);
    Polyline(img, px, area, color, 2, s.dashed);
    // Isolated points (a one-sample series, or a point between two gaps) get a marker.
    for (size_t k = 0; k < px.size(); ++k) {
      const bool prev = k > 0 && std::isfinite(px[k - 1][0]);
      const bool next = k + 1 < px.size() && std::isfinite(px[k + 1][0]);
      if (std::isfinite(px[k][0]) && !prev && !next) {
        cv::circle(img, Fixed(px[k]), 4 << kShift, color, cv::FILLED, cv::LINE_AA, kShift);
      }
    }
    if (!s.name.empty()) legend.push_back({s.name, color, s.dashed, false});
  }
  DrawTitleAndFrame(img, title, area);
  PutCentred(img, x_label, area.x + area.width / 2, kPlotHeightPx - 22, 0.6, kText);
  PutVertical(img, y_label, 24, area.y + area.height / 2, 0.6);
  DrawLegend(img, area, legend, occupied);
  WritePng(path, img);
}

void BarChartPng(const std::string& path, const std::string& title, const std::string& y_label,
                 const std::vector<std::string>& groups, const std::vector<Series>& bars) {
  const cv::Rect area = DataArea();
  const size_t n_groups = std::max<size_t>(groups.size(), 1);
  const size_t n_bars = std::max<size_t>(bars.size(), 1);
  double lo = 0.0, hi = 0.0;
  for (const Series& s : bars) {
    if (s.y.size() < groups.size()) {
      throw std::invalid_argument("bar series '" + s.name + "': needs one value per group");
    }
    for (size_t g = 0; g < groups.size(); ++g) {
      if (!std::isfinite(s.y[g])) continue;
      lo = std::min(lo, s.y[g]);
      hi = std::max(hi, s.y[g]);
    }
  }
  if (hi - lo <= 0.0) hi = lo + 1.0;
  PlotLayout L;
  L.left_px = area.x, L.top_px = area.y, L.width_px = area.width, L.height_px = area.height;
  L.x_min = 0.0, L.x_max = static_cast<double>(n_groups);
  // Headroom for the value labels and the legend above the tallest bar.
  L.y_min = lo < 0.0 ? lo * 1.12 : 0.0;
  L.y_max = hi > 0.0 ? hi * 1.22 : 0.0;
  if (L.y_max - L.y_min <= 0.0) L.y_max = L.y_min + 1.0;
  L.y_tick = NiceStep((L.y_max - L.y_min) / (L.height_px / kTickSpacingPx));

  cv::Mat img(kPlotHeightPx, kPlotWidthPx, CV_8UC3, kWhite);
  DrawYAxis(img, L);
  const double slot_px = static_cast<double>(area.width) / n_groups;
  const double bar_px = 0.8 * slot_px / n_bars;
  // Group labels: shrink the font until the longest fits its slot; when even the smallest font is
  // too wide, stagger them on two rows (each label then has two slots), and cut what still is.
  double label_scale = 0.6;
  for (const std::string& g : groups) {
    while (label_scale > 0.4 && TextSize(g, label_scale).width > slot_px - 6) label_scale -= 0.05;
  }
  bool stagger = false;
  for (const std::string& g : groups) stagger |= TextSize(g, label_scale).width > slot_px - 6;
  // Cut in the middle: run names differ at the end ("..._seed3") as often as at the start.
  auto fitted = [&](const std::string& text) {
    const double room = (stagger ? 2.0 : 1.0) * slot_px - 8;
    if (TextSize(text, label_scale).width <= room) return text;
    for (size_t keep = text.size(); keep > 2; --keep) {
      const std::string cut =
          text.substr(0, (keep + 1) / 2) + ".." + text.substr(text.size() - keep / 2);
      if (TextSize(cut, label_scale).width <= room) return cut;
    }
    return text.substr(0, 1);
  };
  // Value labels above the bars only when every one of them fits its bar.
  const double value_scale = std::clamp(bar_px / 70.0, 0.35, 0.5);
  bool value_labels = true;
  for (const Series& s : bars) {
    for (size_t g = 0; g < groups.size(); ++g) {
      char buf[32];
      std::snprintf(buf, sizeof(buf), "%.3g", s.y[g]);
      value_labels &= TextSize(buf, value_scale).width <= bar_px + 4;
    }
  }
  const double zero_row = L.ToPixel(0.0, 0.0)[1];
  std::vector<std::array<double, 2>> occupied;  // bar and label pixels, to place the legend
  for (size_t g = 0; g < groups.size(); ++g) {
    const double slot_x = area.x + g * slot_px;
    for (size_t b = 0; b < bars.size(); ++b) {
      const double v = bars[b].y[g];
      const double x0 = slot_x + 0.1 * slot_px + b * bar_px;
      if (!std::isfinite(v)) {  // a missing value is marked, not silently absent
        if (value_labels) {
          PutCentred(img, "n/a", static_cast<int>(std::lround(x0 + bar_px / 2)),
                     static_cast<int>(std::lround(zero_row)) - 6, value_scale, kAxis);
        }
        continue;
      }
      const double row = L.ToPixel(0.0, v)[1];
      const cv::Rect r(static_cast<int>(std::lround(x0 + 1)),
                       static_cast<int>(std::lround(std::min(row, zero_row))),
                       std::max(1, static_cast<int>(std::lround(bar_px - 2))),
                       std::max(1, static_cast<int>(std::lround(std::abs(zero_row - row)))));
      cv::rectangle(img, r, Bgr(bars[b].rgb), cv::FILLED);
      for (int y = r.y - 20; y < r.y + r.height; y += 8) {
        for (int x = r.x; x <= r.x + r.width; x += 8) occupied.push_back({double(x), double(y)});
      }
      char buf[32];
      std::snprintf(buf, sizeof(buf), "%.3g", v);
      const int text_y = v >= 0.0 ? r.y - 6 : r.y + r.height + 16;
      if (value_labels) {
        PutCentred(img, buf, r.x + r.width / 2, text_y, value_scale, kText);
      }
    }
    if (g > 0) {
      const int x = static_cast<int>(std::lround(slot_x));
      cv::line(img, {x, area.y + area.height}, {x, area.y + area.height + 6}, kAxis, 1);
    }
    // Centred under the group, but kept inside the page.
    const std::string label = fitted(groups[g]);
    const int half_w = TextSize(label, label_scale).width / 2;
    const int x_centre = std::clamp(static_cast<int>(std::lround(slot_x + slot_px / 2)), half_w + 4,
                                    kPlotWidthPx - half_w - 4);
    PutCentred(img, label, x_centre, area.y + area.height + 28 + (stagger && g % 2 == 1 ? 24 : 0),
               label_scale, kText);
  }
  if (L.y_min < 0.0) {
    const int y = static_cast<int>(std::lround(zero_row));
    cv::line(img, {area.x, y}, {area.x + area.width, y}, kAxis, 1);
  }
  DrawTitleAndFrame(img, title, area);
  PutVertical(img, y_label, 24, area.y + area.height / 2, 0.6);
  std::vector<LegendEntry> legend;
  for (const Series& s : bars) {
    if (!s.name.empty()) legend.push_back({s.name, Bgr(s.rgb), false, true});
  }
  DrawLegend(img, area, legend, occupied);
  WritePng(path, img);
}

}  // namespace tofslam::plot
