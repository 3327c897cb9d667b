// Fills a data directory's ledger with N succeeded deposition jobs and their results, in one
// transaction, for the read-path benchmarks (tests/bench/readpath, tests/bench/server). Each job
// has a label (one per 1000 jobs) and one of three submitters, as a lab's ledger does. The SQL
// names only columns of schema 3, so the seeder of an older build fills its own ledger the same
// way. Usage: adh_bench_seed_results DATA_DIR N
#include "server/store/ledger.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s DATA_DIR N\n", argv[0]);
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  const long n = std::strtol(argv[2], nullptr, 10);
  std::filesystem::create_directories(dir / "snapshots");
  adh::store::Store store(dir / "adhpack.sqlite");
  store.write([n](adh::store::Connection& c) {
    adh::store::Transaction t(c);
    adh::store::Statement job(c,
                              "INSERT INTO jobs(state, spec, spec_hash, seed, code_version, scene, attempts, created_at, "
                              "started_at, finished_at, label, submitter) "
                              "VALUES ('succeeded', ?, ?, ?, 'bench', 'deposition', 1, ?, ?, ?, ?, ?)");
    adh::store::Statement res(c,
                              "INSERT INTO results(job_id, scene, ad, radius_um, work_of_adhesion_mJ_m2, fidelity, phi, "
                              "z_mean, result, summary, finished_at, submitter) VALUES (?, 'deposition', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(0, 1);
    const double radii[] = {1, 5, 10, 50};
    const char* presets[] = {"draft", "standard", "reference"};
    const char* submitters[] = {"alice", "bob", "carol"};
    const double now = adh::store::now_unix();
    for (long i = 0; i < n; ++i) {
      const double ad = std::pow(10.0, -2 + 4 * u(rng)), r = radii[i % 4], w = 5 + 25 * u(rng);
      const double z = 2.2 + 3.8 * u(rng), phi = 0.15 + 0.45 * u(rng);
      nlohmann::json spec{{"scene", "deposition"}, {"seed", i + 1}, {"particles", {{"radius_um", r}, {"count", 1000}}},
                          {"material", {{"work_of_adhesion_mJ_m2", w}}}, {"deposition", {{"adhesion_number", ad}}},
                          {"fidelity", {{"preset", presets[i % 3]}}}};
      nlohmann::json cdf_c = nlohmann::json::array(), cdf_p = nlohmann::json::array();
      for (int k = 0; k <= 60; ++k) {
        cdf_c.push_back(1.0 + k * 0.05);
        cdf_p.push_back(std::exp(-k * 0.1));
      }
      nlohmann::json result{{"ad", ad}, {"froude", 10.0}, {"phi", phi}, {"phi_voronoi", phi * 1.01}, {"z_mean", z},
                            {"z_mean_no_rattlers", z + 0.1}, {"z_distribution", {0.0, 0.1, 0.3, 0.3, 0.2, 0.1}},
                            {"voronoi_cdf", {{"c", cdf_c}, {"p", cdf_p}}}, {"settled", true}, {"sim_time_s", 0.01},
                            {"steps", 1000000}, {"time_step_s", 1e-9}, {"wall_time_s", 60.0},
                            {"particle_steps_per_s", 1.6e7}};
      job.reset();
      job.bind(1, std::string_view(spec.dump())).bind(2, std::string_view("bench-" + std::to_string(i)))
          .bind(3, static_cast<std::int64_t>(i + 1)).bind(4, now).bind(5, now).bind(6, now)
          .bind(7, std::string_view("bench batch " + std::to_string(i / 1000)))
          .bind(8, std::string_view(submitters[i % 3])).run();
      const auto id = c.last_insert_rowid();
      res.reset();
      res.bind(1, id).bind(2, ad).bind(3, r).bind(4, w).bind(5, std::string_view(presets[i % 3])).bind(6, phi)
          .bind(7, z).bind(8, std::string_view(result.dump()))
          .bind(9, std::string_view(adh::store::scalar_summary(result).dump())).bind(10, now)
          .bind(11, std::string_view(submitters[i % 3])).run();
    }
    t.commit();
  }).get();
  std::printf("seeded %ld results into %s\n", n, (dir / "adhpack.sqlite").c_str());
  return 0;
}
