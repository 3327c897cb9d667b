#pragma once
// GET /v1/points: the stored depositions as the dashboard's φ(Ad) and Z(Ad) plots read them, one
// point per (r_p, w, Ad) with its replicas' mean, standard error over the replicas and largest
// fidelity bound of φ and of Z (a sweep's points, GET /v1/sweeps/{id}, over the whole ledger), in
// columns: one array per field, a point's values at the same index of each. The page drew 10 000
// runs from the results CSV, 240 000 fields to split and then group in the browser; this is one
// JSON.parse of a few arrays of numbers (docs/dashboard.md, Speed). A function of the rows alone;
// server_points_test checks it through a real daemon.
#include "server/store/ledger.hpp"

#include <nlohmann/json.hpp>

#include <vector>

namespace adh::http {

// Groups the rows that have an Ad and numeric φ and Z (the others are counted as "left_out");
// `truncated`: the ledger held more matching results than the rows read.
nlohmann::json points_json(const std::vector<store::ResultRow>& rows, bool truncated);

}  // namespace adh::http
