#pragma once
// Merging a results bundle (common/bundle) into the ledger: what POST /v1/import and the offline
// `adhpackd import` share. Every record's spec hash is recomputed from its spec and code version
// (an edited record is refused), then the whole bundle goes in in one transaction, deduplicated
// by spec hash and code version against what the ledger already holds. A bundle whose manifest is
// signed by a key the ledger trusts (`adhpackd key trust`) is stored with origin.trusted true and
// origin.signed_by that key's name; any other is stored untrusted (signed_by null, and
// signer_fingerprint the key's fingerprint when it is signed by a key not trusted here).
#include "bundle/bundle.hpp"
#include "server/store/ledger.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>

namespace adh::server {

struct ImportSummary {
  std::size_t records = 0, imported = 0, existing = 0, snapshots = 0;
  nlohmann::json jobs = nlohmann::json::array();  // [{"id", "spec_hash", "created"}] in record order
  nlohmann::json to_json() const;
};

// Throws bundle::BundleError for a record that does not hold together; store errors pass through.
// `imported_by`: who imported it (the token's name, or "adhpackd import" offline), kept in each run's origin.
ImportSummary import_bundle(store::Store& store, const bundle::Bundle& b, const std::filesystem::path& snapshot_dir,
                            const std::string& imported_by);

}  // namespace adh::server
