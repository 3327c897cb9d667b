#pragma once
// Hand-written SVG plots: valid standalone XML, axes with ticks and labels, and one <g> per data
// set with id="series-NAME" holding a <polyline class="series-NAME"> and/or <circle> markers.
// The legend sits under each panel's frame, never over its curves (<g class="legend"> entries).
#include <string>
#include <utility>
#include <vector>

namespace adh::client::svg {

struct Series {
  std::string name;   // becomes id="series-<name>" (letters, digits, '-')
  std::string label;  // legend text
  std::vector<std::pair<double, double>> points;
  bool line = true, markers = false;
  std::string color = "#1f77b4";
  double marker_radius = 3.5;
  // Optional, one per point (or empty): a vertical error bar of +- errors[i] where it is above 0
  // (<line class="errorbar">); how many runs the point stands for (counts[i] == 1 draws an open
  // marker, data-n on each marker); the marker's tooltip (<title>).
  std::vector<double> errors;
  std::vector<std::size_t> counts;
  std::vector<std::string> point_titles;
};

struct Panel {
  std::string title, x_label, y_label;
  bool log_x = false;
  std::vector<Series> series;
  std::string note;  // one line under the axis label (what the error bars are), none if empty
};

// Panels side by side in one document.
std::string render(const std::string& title, const std::vector<Panel>& panels);
std::string escape(const std::string& text);

}  // namespace adh::client::svg
