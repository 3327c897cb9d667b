#pragma once
// What `adhpack wait` and `sweep --wait` draw on a terminal, as pure functions of what they are
// given (no I/O, no terminal queries): durations, one progress bar per running job that fits the
// terminal's width, and the escape sequence that redraws a block of such lines in place.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace adh::client {

// 42s, 3m07s, 2h05m, 3d04h; "?" for a negative or non-finite time.
std::string duration(double s);

// "[#####-----]": `width` cells between the brackets, the fraction (clamped to [0, 1], NaN as 0)
// of them filled, rounded to the nearest cell.
std::string progress_bar(double fraction, int width);

// One running job as its bar line shows it.
struct BarState {
  std::int64_t id = 0;
  std::string state;              // "running", or "starting" before it reports progress
  bool has_progress = false;      // false: no fraction yet (an empty bar, "starting")
  double fraction = 0;            // deposited (or stepped) fraction, 0..1
  std::optional<double> eta_s;    // the daemon's live ETA
  double sim_time_s = 0;          // simulated time so far
};

// The line of one job, shorter than `columns` (so the terminal never wraps it and a redraw moves
// up exactly one row per line):
//   "job 12 running [##########----------]  50%  ETA 3m07s  t_sim 0.0012 s"
// the bar shrinks (down to 10 cells) before anything else goes; then t_sim, then the bar.
std::string bar_line(const BarState& s, int columns);

// The bytes that replace the `previous_lines` lines drawn last (the cursor at the end of the last
// of them) with `lines`, leaving the cursor at the end of the new last line. With no lines it only
// clears what was drawn; with nothing drawn before it only draws.
std::string redraw(std::size_t previous_lines, const std::vector<std::string>& lines);

}  // namespace adh::client
