#pragma once
// The question before a costly submission (client/cost.hpp has the rule): the dry-run estimate of
// each distinct job (POST /v1/jobs?dry_run=true), added up, then asked on a terminal, refused
// without one, skipped under --yes.
#include "client/context.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace adh::client {

// `specs`: the jobs of the submission (one for submit, a sweep's expansion). `spec_from_stdin`:
// the spec was read from stdin, which then cannot carry the answer. Returns normally to submit;
// throws CliError when the submission is declined (exit 1) or refused without a terminal (exit 2).
// A dry run the daemon does not answer with 200 is left to the submission to report in its own
// words (a bad spec, a missing token); a daemon without estimates (501) is submitted to with a note.
void confirm_cost(const Context& ctx, const std::vector<nlohmann::json>& specs, double threshold_s, bool yes,
                  bool spec_from_stdin);
// The same for a sweep request, from the daemon's own expansion and estimates
// (POST /v1/sweeps?dry_run=true): the client never expands a sweep itself.
void confirm_sweep_cost(const Context& ctx, const nlohmann::json& request, double threshold_s, bool yes, bool from_stdin);

}  // namespace adh::client
