#pragma once
// Answers of the read routes (result listings, the EOS curve, the MLP check, the phase
// diagram), kept until what they read changes. A listing page costs milliseconds to build from
// SQLite and the EOS curve is solved anew for every request, while both change only when a
// result is stored: the second and later identical requests are served from here.
//
// An entry is keyed by the request (target and Authorization header) and holds the store's
// results generation it was computed at; it is served only while that generation is current
// (store::Store::results_generation). Least recently used entries go first once the cache holds
// kMaxCachedResponses answers or kMaxCachedResponseBytes of them.
//
// Each answer is kept once, immutable, and shared by every request it answers (find_shared):
// the I/O thread sends the cached bytes themselves, so a hit copies no 80 kB page.
#include "server/http/message.hpp"

#include <cstddef>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

namespace adh::http {

class ResponseCache {
 public:
  ResponseCache();
  ResponseCache(std::size_t max_entries, std::size_t max_bytes);

  // The answer kept under `key` at `generation`; an entry of another generation is dropped.
  std::optional<Response> find(const std::string& key, std::uint64_t generation);
  // The answer kept under `key` if it is still current, shared, not copied: current if its route
  // reads no stored result (put with reads_results false) or if it was computed at
  // `results_generation`. Null otherwise (a stale entry is dropped); not counted as a miss, since
  // the caller then computes the answer through find/put, which counts it.
  std::shared_ptr<const Response> find_shared(const std::string& key, std::uint64_t results_generation);
  // Keeps `r` under `key` (replacing what was there). An answer larger than an eighth of the
  // byte bound is not kept: one CSV export must not flush every page. `reads_results`: whether
  // the answer depends on the stored results (a listing) or not (the EOS curve, generation 0).
  void put(const std::string& key, std::uint64_t generation, const Response& r, bool reads_results = true);

  struct Stats {
    std::uint64_t hits = 0, misses = 0;
    std::size_t entries = 0, bytes = 0;
  };
  Stats stats() const;

  // Off: find finds nothing and put keeps nothing (`adhpackd serve --no-response-cache`).
  void set_enabled(bool on);
  bool enabled() const;

 private:
  struct Entry {
    std::string key;
    std::uint64_t generation = 0;
    bool reads_results = true;
    std::shared_ptr<const Response> response;
    std::size_t bytes = 0;
  };
  void erase(std::list<Entry>::iterator it);
  // The entry under `key` if `current` says it may be served (a hit, counted), else null (a
  // miss, counted if `count_miss`; a stale entry is dropped). Called with mu_ held.
  template <class Current>
  const Entry* lookup(const std::string& key, Current current, bool count_miss);

  const std::size_t max_entries_, max_bytes_;
  mutable std::mutex mu_;
  std::list<Entry> lru_;  // most recently used first
  std::unordered_map<std::string, std::list<Entry>::iterator> index_;
  std::size_t bytes_ = 0;
  std::uint64_t hits_ = 0, misses_ = 0;
  bool enabled_ = true;
};

}  // namespace adh::http
