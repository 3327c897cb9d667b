# libFuzzer targets for what the daemon reads from the network. Built only with ADH_FUZZ=ON and
# clang; tests/fuzz/run.sh configures such a tree (everything compiled with
# -fsanitize=address,undefined,fuzzer-no-link), builds these and runs each for a bounded time.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ADH_FUZZ=ON needs clang: -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14")
endif()

function(adh_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE adh_server adh_scene adh_api)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

adh_add_fuzzer(fuzz_job_spec)  # JSON body -> api::normalize_job_spec -> scene::preflight
adh_add_fuzzer(fuzz_sweep)     # JSON body -> http::expand_sweep
adh_add_fuzzer(fuzz_query)     # request target -> parse_target, query schemas, cursors; header parsers
adh_add_fuzzer(fuzz_handler)   # a whole request -> http::handle, on a real SQLite ledger
adh_add_fuzzer(fuzz_bundle)    # bundle records and the import wire form -> bundle::from_wire
adh_add_fuzzer(fuzz_snapshot)  # an H5MD file -> snapshot::read_h5md
target_link_libraries(fuzz_snapshot PRIVATE adh_snapshot)
add_custom_target(fuzzers DEPENDS fuzz_job_spec fuzz_sweep fuzz_query fuzz_handler fuzz_bundle fuzz_snapshot)
