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

template <class Current>
const ResponseCache::Entry* ResponseCache::lookup(const std::string& key, Current current, bool count_miss) {
  if (!enabled_) return nullptr;
  auto it = index_.find(key);
  if (it == index_.end() || !current(*it->second)) {
    if (it != index_.end()) erase(it->second);  // of an older generation: never served again
    if (count_miss) ++misses_;
    return nullptr;
  }
  lru_.splice(lru_.begin(), lru_, it->second);
  ++hits_;
  return &*it->second;
}

std::optional<Response> ResponseCache::find(const std::string& key, std::uint64_t generation) {
  std::lock_guard lk(mu_);
  const Entry* e = lookup(key, [&](const Entry& x) { return x.generation == generation; }, true);
  if (!e) return std::nullopt;
  return *e->response;
}

std::shared_ptr<const Response> ResponseCache::find_shared(const std::string& key, std::uint64_t results_generation) {
  std::lock_guard lk(mu_);
  const Entry* e = lookup(key, [&](const Entry& x) { return !x.reads_results || x.generation == results_generation; }, false);
  return e ? e->response : nullptr;
}

void ResponseCache::put(const std::string& key, std::uint64_t generation, const Response& r, bool reads_results) {
  const std::size_t bytes = size_of(key, r);
  if (bytes > max_bytes_ / 8 || max_entries_ == 0) return;
  auto shared = std::make_shared<const Response>(r);  // the copy outside the lock
  std::lock_guard lk(mu_);
  if (!enabled_) return;
  if (auto it = index_.find(key); it != index_.end()) erase(it->second);
  lru_.push_front(Entry{key, generation, reads_results, std::move(shared), bytes});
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
