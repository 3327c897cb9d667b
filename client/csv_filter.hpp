#pragma once
// The rows of the daemon's results CSV (GET /v1/results?format=csv: a header row, RFC 4180
// quoting, a quoted field may hold commas, quotes and line breaks) whose first field, the job id,
// is one of `ids`, at most `max_rows` of them (`more` set when there were more); the header is
// kept, every kept row byte for byte.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace adh::client {

std::string keep_csv_rows(const std::string& csv, const std::vector<std::int64_t>& ids, std::size_t max_rows = SIZE_MAX,
                          bool* more = nullptr);

}  // namespace adh::client
