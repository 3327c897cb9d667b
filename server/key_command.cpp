#include "server/key_command.hpp"

#include "bundle/signature.hpp"
#include "server/config/serve_options.hpp"
#include "server/signing_key.hpp"
#include "server/store/ledger.hpp"
#include "server/token_command.hpp"

#include <CLI/CLI.hpp>

#include <cctype>
#include <fstream>
#include <iostream>
#include <memory>

namespace adh::server {
namespace {

constexpr std::size_t kMaxKeyNameLength = 64;

struct KeyOptions {
  std::filesystem::path data = ServeOptions{}.data;
  std::string config;
  std::string name;
  std::string public_key;
};

std::string key_name_problem(const std::string& name) {
  if (name.empty() || name.size() > kMaxKeyNameLength)
    return "a key's name has 1 to " + std::to_string(kMaxKeyNameLength) + " characters";
  for (unsigned char c : name)
    if (!(std::isalnum(c) || c == '.' || c == '_' || c == '-'))
      return "a key's name may hold only letters, digits, '.', '_' and '-' (got '" + name + "')";
  return {};
}

void print_key(const bundle::SigningKey& key) {
  std::cout << "public_key\t" << key.public_key_base64() << "\nfingerprint\t" << bundle::key_fingerprint(key.public_key_raw())
            << "\n";
}

int run_generate(const std::filesystem::path& data) {
  const bundle::SigningKey key = generate_signing_key(data);
  print_key(key);
  std::cerr << "made the signing key " << (data / kSigningKeyFile).string() << " (owner-only: keep it so; it never leaves "
            << "this machine) and its public half " << (data / kPublicKeyFile).string() << ". `adhpackd run --out DIR --data "
            << data.string() << "` signs with it. Give the public key to the labs that import your bundles; each trusts it with\n"
            << "  adhpackd key trust --data THEIR_DATA NAME " << key.public_key_base64() << "\n"
            << "and should check its fingerprint " << bundle::key_fingerprint(key.public_key_raw())
            << " with you over another channel.\n";
  return 0;
}

int run_show(const std::filesystem::path& data) {
  const auto key = load_signing_key(data);
  if (!key) {
    std::cerr << "error: " << data.string() << " has no signing key (" << kSigningKeyFile << "); `adhpackd key generate --data "
              << data.string() << "` makes one\n";
    return 1;
  }
  print_key(*key);
  std::ifstream pub(data / kPublicKeyFile);
  std::string written;
  if (pub >> written && written != key->public_key_base64())
    std::cerr << "warning: " << (data / kPublicKeyFile).string() << " holds another public key than " << kSigningKeyFile
              << "'s; the one printed above is the private key's own\n";
  return 0;
}

int run_trust(const std::filesystem::path& data, const std::string& name, const std::string& public_key) {
  if (auto why = key_name_problem(name); !why.empty()) {
    std::cerr << "error: " << why << "\n";
    return 2;
  }
  std::string raw;
  try {
    raw = bundle::decode_public_key(public_key);
  } catch (const bundle::SignatureError& e) {
    std::cerr << "error: PUBLIC_KEY: " << e.what() << " (give the other lab's signing-key.pub, or the public_key line of "
              << "their `adhpackd key show`)\n";
    return 2;
  }
  const std::string fingerprint = bundle::key_fingerprint(raw);
  auto st = open_existing_ledger(data, "key");
  const store::TrustOutcome out = st->trust_key(name, bundle::base64_encode(raw), fingerprint, admin_actor());
  if (!out.added) {
    if (out.held_by == name)
      std::cerr << "error: '" << name << "' already names a trusted key; `adhpackd key untrust " << name << "` first to replace it\n";
    else
      std::cerr << "error: that key is trusted already, as '" << out.held_by << "'\n";
    return 1;
  }
  std::cerr << "trusted '" << name << "' (fingerprint " << fingerprint
            << "): bundles its key signs are imported as trusted from the next import on. Check the fingerprint with "
               "the lab it names.\n";
  std::cout << fingerprint << "\n";
  return 0;
}

int run_untrust(const std::filesystem::path& data, const std::string& name) {
  auto st = open_existing_ledger(data, "key");
  if (!st->untrust_key(name, admin_actor())) {
    std::cerr << "error: '" << name << "' names no trusted key (see `adhpackd key list`)\n";
    return 1;
  }
  std::cerr << "'" << name << "' is no longer trusted: its bundles are imported as untrusted from the next import on. "
            << "Runs imported as trusted earlier keep origin.signed_by '" << name << "'.\n";
  return 0;
}

int run_list(const std::filesystem::path& data) {
  auto st = open_existing_ledger(data, "key");
  std::cout << "name\tstate\tfingerprint\tpublic_key\ttrusted_at\ttrusted_by\tuntrusted_at\n";
  for (const auto& k : st->trusted_keys())
    std::cout << k.name << '\t' << (k.untrusted_at ? "untrusted" : "trusted") << '\t' << k.fingerprint << '\t'
              << k.public_key << '\t' << utc_time(k.trusted_at) << '\t' << k.trusted_by << '\t'
              << (k.untrusted_at ? utc_time(*k.untrusted_at) : "-") << '\n';
  return 0;
}

void guarded(int& exit_code, const std::function<int()>& body) { run_admin_action(exit_code, "adhpackd-key", body); }
}  // namespace

void add_key_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<KeyOptions>();
  auto* cmd = app.add_subcommand("key", "The daemon's bundle-signing key, and the other labs' keys it trusts");
  cmd->add_option("--data", o->data, "the daemon's data directory")->capture_default_str();
  cmd->add_option("--config", o->config, "the daemon's JSON config file (its \"data\" key)")->check(CLI::ExistingFile);
  cmd->require_subcommand(1);
  cmd->footer("\nExample:\n  adhpackd key generate --data /var/lib/adhpack\n"
              "  adhpackd key trust --data /var/lib/adhpack lab-b \"$(cat lab-b-signing-key.pub)\"\n"
              "  adhpackd key list --data /var/lib/adhpack\n");

  auto* gen = cmd->add_subcommand("generate", "Make this daemon's Ed25519 key pair and print its public key (refuses if it has one)");
  gen->fallthrough();  // --data and --config may follow the action too
  gen->callback([gen, o, &exit_code] { guarded(exit_code, [&] { return run_generate(admin_data_dir(gen, o->data, o->config)); }); });

  auto* show = cmd->add_subcommand("show", "Print this daemon's public key and its fingerprint");
  show->fallthrough();
  show->callback([show, o, &exit_code] { guarded(exit_code, [&] { return run_show(admin_data_dir(show, o->data, o->config)); }); });

  auto* trust = cmd->add_subcommand("trust", "Import bundles signed by PUBLIC_KEY as trusted, naming them NAME");
  trust->add_option("NAME", o->name, "the lab's name: letters, digits, . _ - (at most 64)")->required();
  trust->add_option("PUBLIC_KEY", o->public_key, "its public key: base64 of 32 bytes (its signing-key.pub)")->required();
  trust->fallthrough();
  trust->callback([trust, o, &exit_code] {
    guarded(exit_code, [&] { return run_trust(admin_data_dir(trust, o->data, o->config), o->name, o->public_key); });
  });

  auto* untrust = cmd->add_subcommand("untrust", "Stop trusting NAME's key (runs imported earlier keep their origin)");
  untrust->add_option("NAME", o->name, "the name it was trusted as")->required();
  untrust->fallthrough();
  untrust->callback([untrust, o, &exit_code] {
    guarded(exit_code, [&] { return run_untrust(admin_data_dir(untrust, o->data, o->config), o->name); });
  });

  auto* list = cmd->add_subcommand("list", "The trusted keys: name, trusted or untrusted, fingerprint, key, when and by whom");
  list->fallthrough();
  list->callback([list, o, &exit_code] { guarded(exit_code, [&] { return run_list(admin_data_dir(list, o->data, o->config)); }); });
}

}  // namespace adh::server
