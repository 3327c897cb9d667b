#pragma once
// Hand-written SVG plots: valid standalone XML, axes with ticks and labels, and one <g> per data
// set with id="series-NAME" holding a <polyline class="series-NAME"> and/or <circle> markers.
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
};

struct Panel {
  std::string title, x_label, y_label;
  bool log_x = false;
  std::vector<Series> series;
};

// Panels side by side in one document.
std::string render(const std::string& title, const std::vector<Panel>& panels);
std::string escape(const std::string& text);

}  // namespace adh::client::svg
