#include "client/svg.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace adh::client::svg {
namespace {
constexpr double kPanelW = 520, kPanelH = 400;
constexpr double kLeft = 70, kRight = 20, kTop = 40, kBottom = 60;
constexpr double kTitleH = 36;
constexpr double kNoteH = 18, kLegendRowH = 16, kLegendPad = 10;
constexpr std::size_t kShortLabel = 32;  // legend labels up to this long go two to a row

// The legend's rows under the frame: two entries a row when every label is short.
std::size_t legend_columns(const Panel& p) {
  for (const auto& s : p.series)
    if (s.label.size() + 7 > kShortLabel) return 1;  // " (none)" may follow a label
  return 2;
}
std::size_t legend_rows(const Panel& p) {
  const std::size_t c = legend_columns(p);
  return (p.series.size() + c - 1) / c;
}
double panel_height(const Panel& p) {
  return kPanelH + (p.note.empty() ? 0 : kNoteH) + kLegendRowH * static_cast<double>(legend_rows(p)) + kLegendPad;
}

std::string num(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}
std::string tick_label(double v) {
  char buf[48];
  if (v != 0 && (std::fabs(v) < 1e-3 || std::fabs(v) >= 1e5)) std::snprintf(buf, sizeof buf, "%.0e", v);
  else std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// "Nice" linear ticks (1, 2, 5 × 10^k) covering [lo, hi].
std::vector<double> nice_ticks(double& lo, double& hi) {
  if (!(hi > lo)) {
    const double d = lo == 0 ? 1 : std::fabs(lo) * 0.1;
    lo -= d;
    hi += d;
  }
  const double raw = (hi - lo) / 5;
  const double mag = std::pow(10, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  lo = std::floor(lo / step) * step;
  hi = std::ceil(hi / step) * step;
  std::vector<double> t;
  for (double v = lo; v <= hi + step * 1e-9; v += step) t.push_back(std::fabs(v) < step * 1e-9 ? 0 : v);
  return t;
}

std::string fmt_err(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string safe_name(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '-';
  return out;
}

void panel(std::ostringstream& o, const Panel& p, double ox, double oy) {
  const double w = kPanelW - kLeft - kRight, h = kPanelH - kTop - kBottom;
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  for (const auto& s : p.series)
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      const auto [x, y] = s.points[i];
      if (!std::isfinite(x) || !std::isfinite(y) || (p.log_x && x <= 0)) continue;
      const double xv = p.log_x ? std::log10(x) : x;
      const double e = i < s.errors.size() && std::isfinite(s.errors[i]) && s.errors[i] > 0 ? s.errors[i] : 0.0;
      xlo = std::min(xlo, xv), xhi = std::max(xhi, xv), ylo = std::min(ylo, y - e), yhi = std::max(yhi, y + e);
    }
  if (!std::isfinite(xlo)) xlo = 0, xhi = 1, ylo = 0, yhi = 1;
  std::vector<double> xt;
  if (p.log_x) {
    xlo = std::floor(xlo), xhi = std::ceil(xhi);
    if (xhi <= xlo) xhi = xlo + 1;
    for (double d = xlo; d <= xhi; d += 1) xt.push_back(d);
  } else {
    xt = nice_ticks(xlo, xhi);
  }
  std::vector<double> yt = nice_ticks(ylo, yhi);
  auto X = [&](double x) { return ox + kLeft + ((p.log_x ? std::log10(x) : x) - xlo) / (xhi - xlo) * w; };
  auto Y = [&](double y) { return oy + kTop + h - (y - ylo) / (yhi - ylo) * h; };

  o << "<g class=\"panel\">\n";
  o << "<text class=\"panel-title\" x=\"" << num(ox + kLeft + w / 2) << "\" y=\"" << num(oy + kTop - 14)
    << "\" text-anchor=\"middle\" font-size=\"14\">" << escape(p.title) << "</text>\n";
  o << "<rect x=\"" << num(ox + kLeft) << "\" y=\"" << num(oy + kTop) << "\" width=\"" << num(w) << "\" height=\""
    << num(h) << "\" fill=\"none\" stroke=\"#000\"/>\n";
  o << "<g class=\"axis x-axis\" font-size=\"11\" text-anchor=\"middle\">\n";
  for (double t : xt) {
    const double xv = p.log_x ? std::pow(10, t) : t;
    const double px = ox + kLeft + (t - xlo) / (xhi - xlo) * w;
    o << "<line x1=\"" << num(px) << "\" y1=\"" << num(oy + kTop + h) << "\" x2=\"" << num(px) << "\" y2=\""
      << num(oy + kTop + h + 5) << "\" stroke=\"#000\"/>";
    o << "<text x=\"" << num(px) << "\" y=\"" << num(oy + kTop + h + 18) << "\">" << escape(tick_label(xv))
      << "</text>\n";
  }
  o << "<text class=\"axis-label\" x=\"" << num(ox + kLeft + w / 2) << "\" y=\"" << num(oy + kPanelH - 18)
    << "\" font-size=\"13\">" << escape(p.x_label) << "</text>\n</g>\n";
  o << "<g class=\"axis y-axis\" font-size=\"11\" text-anchor=\"end\">\n";
  for (double t : yt) {
    const double py = Y(t);
    o << "<line x1=\"" << num(ox + kLeft - 5) << "\" y1=\"" << num(py) << "\" x2=\"" << num(ox + kLeft) << "\" y2=\""
      << num(py) << "\" stroke=\"#000\"/>";
    o << "<text x=\"" << num(ox + kLeft - 8) << "\" y=\"" << num(py + 4) << "\">" << escape(tick_label(t))
      << "</text>\n";
  }
  const double lx = ox + 18, ly = oy + kTop + h / 2;
  o << "<text class=\"axis-label\" x=\"" << num(lx) << "\" y=\"" << num(ly) << "\" font-size=\"13\" "
    << "text-anchor=\"middle\" transform=\"rotate(-90 " << num(lx) << " " << num(ly) << ")\">" << escape(p.y_label)
    << "</text>\n</g>\n";

  if (!p.note.empty())
    o << "<text class=\"plot-note\" x=\"" << num(ox + kLeft) << "\" y=\"" << num(oy + kPanelH + 12) << "\" font-size=\"11\">"
      << escape(p.note) << "</text>\n";
  const std::size_t columns = legend_columns(p);
  const double legend_top = oy + kPanelH + (p.note.empty() ? 0 : kNoteH);
  std::size_t entry = 0;
  for (const auto& s : p.series) {
    const std::string id = "series-" + safe_name(s.name);
    o << "<g id=\"" << id << "\" class=\"series\" data-points=\"" << s.points.size() << "\">\n";
    o << "<title>" << escape(s.label) << "</title>\n";
    struct Pt {
      double x, y, err;
      std::size_t n;
      std::string title;
    };
    std::vector<Pt> pts;
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      const auto [x, y] = s.points[i];
      if (!std::isfinite(x) || !std::isfinite(y) || (p.log_x && x <= 0)) continue;
      pts.push_back({x, y, i < s.errors.size() && std::isfinite(s.errors[i]) ? s.errors[i] : 0.0,
                     i < s.counts.size() ? s.counts[i] : 0, i < s.point_titles.size() ? s.point_titles[i] : std::string()});
    }
    if (s.line && pts.size() >= 2) {
      o << "<polyline class=\"" << id << "\" fill=\"none\" stroke=\"" << s.color << "\" stroke-width=\"1.8\" points=\"";
      for (std::size_t i = 0; i < pts.size(); ++i) o << (i ? " " : "") << num(X(pts[i].x)) << "," << num(Y(pts[i].y));
      o << "\"/>\n";
    }
    for (const auto& q : pts) {  // error bars under the markers: a vertical line with caps
      if (!(q.err > 0)) continue;
      const double px = X(q.x), top = Y(q.y + q.err), bottom = Y(q.y - q.err);
      o << "<g class=\"errorbar\" data-err=\"" << fmt_err(q.err) << "\" stroke=\"" << s.color << "\" stroke-width=\"1.2\">"
        << "<line x1=\"" << num(px) << "\" y1=\"" << num(top) << "\" x2=\"" << num(px) << "\" y2=\"" << num(bottom) << "\"/>"
        << "<line x1=\"" << num(px - 4) << "\" y1=\"" << num(top) << "\" x2=\"" << num(px + 4) << "\" y2=\"" << num(top) << "\"/>"
        << "<line x1=\"" << num(px - 4) << "\" y1=\"" << num(bottom) << "\" x2=\"" << num(px + 4) << "\" y2=\"" << num(bottom)
        << "\"/></g>\n";
    }
    if (s.markers || (s.line && pts.size() == 1))
      for (const auto& q : pts) {
        const bool open = q.n == 1;  // one run: no standard error, drawn open
        o << "<circle class=\"" << id << "\" cx=\"" << num(X(q.x)) << "\" cy=\"" << num(Y(q.y)) << "\" r=\""
          << num(s.marker_radius) << "\" fill=\"" << (open ? std::string("#fff") : s.color) << "\" stroke=\""
          << (open ? s.color : std::string("#000")) << "\" stroke-width=\"" << (open ? "1.5" : "0.5") << "\"";
        if (q.n > 0) o << " data-n=\"" << q.n << "\"";
        if (q.title.empty()) o << "/>\n";
        else o << "><title>" << escape(q.title) << "</title></circle>\n";
      }
    o << "</g>\n";
    // Legend entry: under the frame, `columns` to a row.
    const double ey = legend_top + kLegendRowH * static_cast<double>(entry / columns + 1);
    const double ex = ox + kLeft + (w / static_cast<double>(columns)) * static_cast<double>(entry % columns);
    ++entry;
    o << "<g class=\"legend\"><line x1=\"" << num(ex) << "\" y1=\"" << num(ey - 4) << "\" x2=\"" << num(ex + 18)
      << "\" y2=\"" << num(ey - 4) << "\" stroke=\"" << s.color << "\" stroke-width=\"" << (s.line ? "2" : "0")
      << "\"/><circle cx=\"" << num(ex + 9) << "\" cy=\"" << num(ey - 4) << "\" r=\"" << (s.markers ? "3" : "0")
      << "\" fill=\"" << s.color << "\"/><text x=\"" << num(ex + 24) << "\" y=\"" << num(ey) << "\" font-size=\"11\">"
      << escape(s.label + (pts.empty() ? " (none)" : "")) << "</text></g>\n";
  }
  o << "</g>\n";
}
}  // namespace

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        if (static_cast<unsigned char>(c) >= 0x20 || c == '\n' || c == '\t') out += c;
    }
  }
  return out;
}

std::string render(const std::string& title, const std::vector<Panel>& panels) {
  const double width = kPanelW * static_cast<double>(std::max<std::size_t>(1, panels.size()));
  double tallest = kPanelH;
  for (const auto& p : panels) tallest = std::max(tallest, panel_height(p));
  const double height = tallest + kTitleH;
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << num(width) << "\" height=\""
    << num(height) << "\" viewBox=\"0 0 " << num(width) << " " << num(height)
    << "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n";
  o << "<title>" << escape(title) << "</title>\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n";
  o << "<text class=\"plot-title\" x=\"" << num(width / 2) << "\" y=\"24\" text-anchor=\"middle\" font-size=\"16\">"
    << escape(title) << "</text>\n";
  for (std::size_t i = 0; i < panels.size(); ++i) panel(o, panels[i], kPanelW * static_cast<double>(i), kTitleH);
  o << "</svg>\n";
  return o.str();
}

}  // namespace adh::client::svg
