// The named tokens and the admin log of the ledger (schema version 2). `adhpackd token ...`
// writes them from its own process while the daemon serves: SQLite's WAL lets both write, and
// the daemon reads the table on every authenticated request, so a revoke holds at once.
#include "server/store/ledger.hpp"

namespace adh::store {
namespace {
void log_admin(Connection& c, double at, const std::string& actor, const char* action, const std::string& subject) {
  Statement s(c, "INSERT INTO admin_log(at, actor, action, subject) VALUES (?, ?, ?, ?)");
  s.bind(1, at).bind(2, std::string_view(actor)).bind(3, std::string_view(action)).bind(4, std::string_view(subject)).run();
}
}  // namespace

bool Store::add_token(const std::string& name, const std::string& sha256_hex, const std::string& actor) {
  return write([&](Connection& c) {
           Transaction t(c);
           {
             Statement q(c, "SELECT revoked_at IS NULL FROM tokens WHERE name = ?");
             q.bind(1, std::string_view(name));
             if (q.step() && q.get_int(0) != 0) return false;  // a live token: revoke it first
           }
           const double now = now_unix();
           Statement s(c,
                       "INSERT INTO tokens(name, sha256, created_at, created_by) VALUES (?, ?, ?, ?) "
                       "ON CONFLICT(name) DO UPDATE SET sha256 = excluded.sha256, created_at = excluded.created_at, "
                       "created_by = excluded.created_by, revoked_at = NULL");
           s.bind(1, std::string_view(name)).bind(2, std::string_view(sha256_hex)).bind(3, now).bind(4, std::string_view(actor)).run();
           log_admin(c, now, actor, "token add", name);
           t.commit();
           return true;
         })
      .get();
}

bool Store::revoke_token(const std::string& name, const std::string& actor) {
  return write([&](Connection& c) {
           Transaction t(c);
           const double now = now_unix();
           Statement s(c, "UPDATE tokens SET revoked_at = ? WHERE name = ? AND revoked_at IS NULL");
           s.bind(1, now).bind(2, std::string_view(name)).run();
           if (c.changes() != 1) return false;
           log_admin(c, now, actor, "token revoke", name);
           t.commit();
           return true;
         })
      .get();
}

std::vector<TokenRow> Store::tokens() {
  return read([](Connection& c) {
    Statement s(c, "SELECT name, created_at, created_by, revoked_at FROM tokens ORDER BY name");
    std::vector<TokenRow> out;
    while (s.step()) out.push_back({s.get_text(0), s.get_double(1), s.get_text(2), s.get_opt_double(3)});
    return out;
  });
}

std::vector<TokenHash> Store::live_token_hashes() {
  return read([](Connection& c) {
    Statement s(c, "SELECT name, sha256 FROM tokens WHERE revoked_at IS NULL");
    std::vector<TokenHash> out;
    while (s.step()) out.push_back({s.get_text(0), s.get_text(1)});
    return out;
  });
}

bool Store::tokens_configured() {
  return read([](Connection& c) {
    Statement s(c, "SELECT EXISTS(SELECT 1 FROM tokens)");
    return s.step() && s.get_int(0) != 0;
  });
}

std::vector<AdminLogRow> Store::admin_log(int limit) {
  return read([limit](Connection& c) {
    Statement s(c, "SELECT at, actor, action, subject FROM (SELECT * FROM admin_log ORDER BY id DESC LIMIT ?) ORDER BY id");
    s.bind(1, static_cast<std::int64_t>(limit));
    std::vector<AdminLogRow> out;
    while (s.step()) out.push_back({s.get_double(0), s.get_text(1), s.get_text(2), s.get_text(3)});
    return out;
  });
}

}  // namespace adh::store
