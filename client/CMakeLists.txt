# adhpack: the thin CLI client of adhpackd. It speaks HTTP(S)/JSON only: nlohmann_json, Beast
# (header-only), OpenSSL, CLI11, the header-only common/api/ascii.hpp (header names) and adh_bundle
# (the results-exchange format: JSON + SHA-256) -- never the engine (adh_engine/adh_scene) or
# another library of common/.
find_package(Boost 1.74 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(OpenSSL REQUIRED)  # https:// (Beast's ssl_stream), the certificate checked against the host

# What the client draws and decides as pure functions (progress bars, durations, the cost rule
# before a submission, a sweep's expansion, the plots' statistics): no I/O, unit-tested alone
# (tests/client/unit).
add_library(adh_client_text STATIC bars.cpp cost.cpp csv_filter.cpp)
target_include_directories(adh_client_text PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(adh_client_text PUBLIC nlohmann_json::nlohmann_json)
adh_no_gcc12_restrict_false_positives(adh_client_text)

add_executable(adhpack
  main.cpp
  confirm.cpp
  context.cpp
  http.cpp
  output.cpp
  progress.cpp
  svg.cpp
  commands/submit.cpp
  commands/sweep.cpp
  commands/status.cpp
  commands/wait.cpp
  commands/list.cpp
  commands/results.cpp
  commands/selection.cpp
  commands/eos.cpp
  commands/mlp.cpp
  commands/phase_diagram.cpp
  commands/cancel.cpp
  commands/download.cpp
  commands/health.cpp
  commands/plot.cpp
  commands/export.cpp
  commands/import.cpp
  commands/predict.cpp
  commands/suggest.cpp)
target_include_directories(adhpack PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(adhpack PRIVATE adh_client_text adh_bundle adh_json adh_net nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_definitions(adhpack PRIVATE ADH_CODE_VERSION="${ADH_CODE_VERSION}")
adh_no_gcc12_restrict_false_positives(adhpack)  # top-level CMakeLists.txt says why
install(TARGETS adhpack RUNTIME DESTINATION bin)
