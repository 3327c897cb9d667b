#include "client/bars.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace adh::client {

std::string duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char buf[32];
  const long long t = std::llround(s);
  if (s < 59.5) std::snprintf(buf, sizeof buf, "%llds", t);
  else if (t < 3600) std::snprintf(buf, sizeof buf, "%lldm%02llds", t / 60, t % 60);
  else if (t < 86400) std::snprintf(buf, sizeof buf, "%lldh%02lldm", t / 3600, (t % 3600) / 60);
  else std::snprintf(buf, sizeof buf, "%lldd%02lldh", t / 86400, (t % 86400) / 3600);
  return buf;
}

std::string progress_bar(double fraction, int width) {
  width = std::max(width, 1);
  if (!std::isfinite(fraction)) fraction = 0;
  const int full = static_cast<int>(std::lround(std::clamp(fraction, 0.0, 1.0) * width));
  return "[" + std::string(static_cast<std::size_t>(full), '#') + std::string(static_cast<std::size_t>(width - full), '-') + "]";
}

namespace {
constexpr int kMaxBarWidth = 40, kMinBarWidth = 10;

std::string pad(std::string s, std::size_t width) {
  if (s.size() < width) s.append(width - s.size(), ' ');
  return s;
}
}  // namespace

std::string bar_line(const BarState& s, int columns) {
  columns = std::max(columns, 20);
  const std::string head = "job " + std::to_string(s.id) + " " + (s.has_progress ? s.state : std::string("starting")) + " ";
  // The figures after the bar take a fixed width, so the bar keeps its length from one redraw to
  // the next: " 50%  ETA 3m07s" and "  t_sim 0.0012 s" padded to their widest.
  std::string tail, sim;
  if (s.has_progress) {
    char buf[48];
    std::snprintf(buf, sizeof buf, " %3.0f%%", std::clamp(std::isfinite(s.fraction) ? s.fraction : 0.0, 0.0, 1.0) * 100.0);
    tail = buf + std::string("  ETA ") + pad(s.eta_s ? duration(*s.eta_s) : std::string("?"), 5);
    std::snprintf(buf, sizeof buf, "  t_sim %.3g s", s.sim_time_s);
    sim = pad(buf, 18);
  }
  const int room = columns - 1;  // a line as wide as the terminal wraps on some terminals
  auto width_for = [&](const std::string& t) { return room - static_cast<int>(head.size() + t.size()) - 2; };
  std::string line;
  if (width_for(tail + sim) >= kMinBarWidth) {
    line = head + progress_bar(s.fraction, std::min(kMaxBarWidth, width_for(tail + sim))) + tail + sim;
  } else if (width_for(tail) >= kMinBarWidth) {
    line = head + progress_bar(s.fraction, std::min(kMaxBarWidth, width_for(tail))) + tail;
  } else {
    line = head + tail.substr(tail.empty() ? 0 : 1);  // no room for a bar: the figures alone
  }
  if (static_cast<int>(line.size()) > room) line.resize(static_cast<std::size_t>(room));
  while (!line.empty() && line.back() == ' ') line.pop_back();
  return line;
}

std::string redraw(std::size_t previous_lines, const std::vector<std::string>& lines) {
  std::string out;
  if (previous_lines > 0) {
    out += "\r";
    if (previous_lines > 1) out += "\033[" + std::to_string(previous_lines - 1) + "A";
    out += "\033[J";  // clear from the block's first line to the end of the screen
  }
  for (std::size_t i = 0; i < lines.size(); ++i) out += (i ? "\n" : "") + lines[i];
  return out;
}

}  // namespace adh::client
