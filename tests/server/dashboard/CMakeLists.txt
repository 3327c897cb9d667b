# The dashboard in a real browser: Debian's Chromium driven by puppeteer-core (both installed by
# deploy/install-deps.sh) against a real adhpackd. Skips (exit 77) only where Chromium cannot start.
if(ADH_DASHBOARD_BUILT)
  # The plots of a large ledger are checked on one seeded by adh_bench_seed_results, which exists
  # where the benchmarks are built (tests/bench).
  add_test(NAME dashboard_browser
           COMMAND ${ADH_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_test.mjs
                   --adhpackd $<TARGET_FILE:adhpackd> --dashboard ${ADH_DASHBOARD_BUILD_DIR}
                   "$<$<TARGET_EXISTS:adh_bench_seed_results>:--seeder;$<TARGET_FILE:adh_bench_seed_results>>"
           COMMAND_EXPAND_LISTS)
else()
  add_test(NAME dashboard_browser
           COMMAND sh -c "echo 'the dashboard is not bundled: run deploy/install-deps.sh (npm ci in server/dashboard), then cmake again' >&2; exit 1")
endif()
set_tests_properties(dashboard_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS "server;browser")

# The page's data logic (CSV reader, the plots' series and error bars, the packing decoder, the
# cost of a submission, the map's lattice and runs, the form's prediction text) under node's own
# test runner; it needs no npm package.
if(ADH_NODE)
  add_test(NAME dashboard_logic COMMAND ${ADH_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/logic_test.mjs)
  set_tests_properties(dashboard_logic PROPERTIES TIMEOUT 60 LABELS "server")
endif()
