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
#include "server/http/message.hpp"

#include <cstddef>
#include <cstdint>
#include <list>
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
  // Keeps `r` under `key` (replacing what was there). An answer larger than an eighth of the
  // byte bound is not kept: one CSV export must not flush every page.
  void put(const std::string& key, std::uint64_t generation, const Response& r);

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
    Response response;
    std::size_t bytes = 0;
  };
  void erase(std::list<Entry>::iterator it);

  const std::size_t max_entries_, max_bytes_;
  mutable std::mutex mu_;
  std::list<Entry> lru_;  // most recently used first
  std::unordered_map<std::string, std::list<Entry>::iterator> index_;
  std::size_t bytes_ = 0;
  std::uint64_t hits_ = 0, misses_ = 0;
  bool enabled_ = true;
};

}  // namespace adh::http
