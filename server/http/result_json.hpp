#pragma once
// A stored result as the API shows it. A listing page is written as text, each row's stored
// summary spliced in as it is: parsing it into a tree and dumping it again (with the tree of
// the page around it) was most of a listing's time. The page is byte for byte what dumping
// the tree (result_json) gives; the handler tests check both against each other.
#include "server/store/ledger.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace adh::http {

// The tree of one result: `full` carries the whole document (GET /v1/results/{id}), else the
// scalar summary (listings, CSV rows; needs row.summary parsed).
nlohmann::json result_json(const store::ResultRow& r, bool full);

// {"items": [the first n rows as result_json(row, false)], "next_cursor": next or null}, as
// safe_dump writes it, from each row's summary_text.
std::string result_page(const std::vector<store::ResultRow>& rows, std::size_t n, const std::optional<std::string>& next);

}  // namespace adh::http
