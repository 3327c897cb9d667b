#include "client/csv_filter.hpp"

#include <algorithm>

namespace adh::client {

std::string keep_csv_rows(const std::string& csv, const std::vector<std::int64_t>& ids, std::size_t max_rows, bool* more) {
  std::size_t kept = 0;
  if (more) *more = false;
  std::vector<std::int64_t> sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  std::string out;
  bool header = true;
  std::size_t i = 0;
  while (i < csv.size()) {
    // One record: up to a line break outside quotes (CRLF or LF), the break included.
    const std::size_t start = i;
    bool quoted = false;
    std::size_t first_end = std::string::npos;  // where the first field ends
    for (; i < csv.size(); ++i) {
      const char c = csv[i];
      if (c == '"') quoted = !quoted;  // a doubled quote toggles twice
      else if (!quoted && c == ',' && first_end == std::string::npos) first_end = i;
      else if (!quoted && c == '\n') {
        ++i;
        break;
      }
    }
    const std::string record = csv.substr(start, i - start);
    if (header) {
      out += record;
      header = false;
      continue;
    }
    std::string first = csv.substr(start, (first_end == std::string::npos ? i : first_end) - start);
    while (!first.empty() && (first.back() == '\n' || first.back() == '\r')) first.pop_back();
    if (first.size() >= 2 && first.front() == '"' && first.back() == '"') first = first.substr(1, first.size() - 2);
    if (first.empty() || first.find_first_not_of("0123456789") != std::string::npos || first.size() > 18) continue;
    if (!std::binary_search(sorted.begin(), sorted.end(), std::stoll(first))) continue;
    if (kept == max_rows) {
      if (more) *more = true;
      break;
    }
    out += record;
    ++kept;
  }
  return out;
}

}  // namespace adh::client
