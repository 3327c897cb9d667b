#include "server/http/response_cache.hpp"

#include "server/config/limits.hpp"

namespace adh::http {
namespace lim = adh::server::limits;

namespace {
std::size_t size_of(const std::string& key, const Response& r) {
  std::size_t n = key.size() + r.body.size() + r.content_type.size() + sizeof(Response);
  for (const auto& [k, v] : r.headers) n += k.size() + v.size();
  return n;
}
}  // namespace

ResponseCache::ResponseCache() : ResponseCache(lim::kMaxCachedResponses, lim::kMaxCachedResponseBytes) {}

ResponseCache::ResponseCache(std::size_t max_entries, std::size_t max_bytes)
    : max_entries_(max_entries), max_bytes_(max_bytes) {}

std::optional<Response> ResponseCache::find(const std::string& key, std::uint64_t generation) {
  std::lock_guard lk(mu_);
  if (!enabled_) return std::nullopt;
  auto it = index_.find(key);
  if (it == index_.end() || it->second->generation != generation) {
    if (it != index_.end()) erase(it->second);  // of an older generation: never served again
    ++misses_;
    return std::nullopt;
  }
  lru_.splice(lru_.begin(), lru_, it->second);
  ++hits_;
  return it->second->response;
}

void ResponseCache::put(const std::string& key, std::uint64_t generation, const Response& r) {
  const std::size_t bytes = size_of(key, r);
  std::lock_guard lk(mu_);
  if (!enabled_ || bytes > max_bytes_ / 8 || max_entries_ == 0) return;
  if (auto it = index_.find(key); it != index_.end()) erase(it->second);
  lru_.push_front(Entry{key, generation, r, bytes});
  index_.emplace(key, lru_.begin());
  bytes_ += bytes;
  while (lru_.size() > max_entries_ || bytes_ > max_bytes_) erase(std::prev(lru_.end()));
}

void ResponseCache::erase(std::list<Entry>::iterator it) {
  bytes_ -= it->bytes;
  index_.erase(it->key);
  lru_.erase(it);
}

ResponseCache::Stats ResponseCache::stats() const {
  std::lock_guard lk(mu_);
  return {hits_, misses_, lru_.size(), bytes_};
}

void ResponseCache::set_enabled(bool on) {
  std::lock_guard lk(mu_);
  enabled_ = on;
  if (!on) {
    lru_.clear();
    index_.clear();
    bytes_ = 0;
  }
}

bool ResponseCache::enabled() const {
  std::lock_guard lk(mu_);
  return enabled_;
}

}  // namespace adh::http
