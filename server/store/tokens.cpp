// The named tokens and the admin log of the ledger (schema version 3), and the other labs' trusted
// keys (schema version 6). `adhpackd token ...` and `adhpackd key trust|untrust` write them from
// their own process while the daemon serves: SQLite's WAL lets both write, and the daemon reads
// the tokens on every authenticated request and the keys on every import, so a change holds at once.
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

TrustOutcome Store::trust_key(const std::string& name, const std::string& public_key, const std::string& fingerprint,
                              const std::string& actor) {
  return write([&](Connection& c) {
           Transaction t(c);
           {
             Statement q(c, "SELECT name FROM trusted_keys WHERE untrusted_at IS NULL AND (name = ? OR public_key = ?) LIMIT 1");
             q.bind(1, std::string_view(name)).bind(2, std::string_view(public_key));
             if (q.step()) return TrustOutcome{false, q.get_text(0)};
           }
           const double now = now_unix();
           Statement s(c,
                       "INSERT INTO trusted_keys(name, public_key, fingerprint, trusted_at, trusted_by) VALUES (?, ?, ?, ?, ?)");
           s.bind(1, std::string_view(name))
               .bind(2, std::string_view(public_key))
               .bind(3, std::string_view(fingerprint))
               .bind(4, now)
               .bind(5, std::string_view(actor))
               .run();
           log_admin(c, now, actor, "key trust", name + " " + fingerprint);
           t.commit();
           return TrustOutcome{true, {}};
         })
      .get();
}

bool Store::untrust_key(const std::string& name, const std::string& actor) {
  return write([&](Connection& c) {
           Transaction t(c);
           std::string fingerprint;
           {
             Statement q(c, "SELECT fingerprint FROM trusted_keys WHERE name = ? AND untrusted_at IS NULL");
             q.bind(1, std::string_view(name));
             if (!q.step()) return false;
             fingerprint = q.get_text(0);
           }
           const double now = now_unix();
           Statement s(c, "UPDATE trusted_keys SET untrusted_at = ? WHERE name = ? AND untrusted_at IS NULL");
           s.bind(1, now).bind(2, std::string_view(name)).run();
           log_admin(c, now, actor, "key untrust", name + " " + fingerprint);
           t.commit();
           return true;
         })
      .get();
}

std::vector<TrustedKeyRow> Store::trusted_keys() {
  return read([](Connection& c) {
    Statement s(c,
                "SELECT name, public_key, fingerprint, trusted_at, trusted_by, untrusted_at FROM trusted_keys "
                "ORDER BY name, id");
    std::vector<TrustedKeyRow> out;
    while (s.step())
      out.push_back({s.get_text(0), s.get_text(1), s.get_text(2), s.get_double(3), s.get_text(4), s.get_opt_double(5)});
    return out;
  });
}

std::optional<std::string> Store::trusted_key_name(const std::string& public_key) {
  return read([&](Connection& c) -> std::optional<std::string> {
    Statement s(c, "SELECT name FROM trusted_keys WHERE public_key = ? AND untrusted_at IS NULL");
    s.bind(1, std::string_view(public_key));
    if (s.step()) return s.get_text(0);
    return std::nullopt;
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
