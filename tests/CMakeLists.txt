find_package(GTest REQUIRED)
include(GoogleTest)

# adh_add_gtest(NAME SOURCES a.cpp b.cpp LIBS lib1 lib2 [LABELS l] [TIMEOUT s])
function(adh_add_gtest name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  adh_no_gcc12_restrict_false_positives(${name})  # the top-level CMakeLists.txt says why
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main Threads::Threads)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}")
  # The sanitizer tree of .ci/run builds and runs the tests of these labels (ADH_SANITIZED_LABELS):
  # every unit, server and EOS test, and the physics tests labelled `sanitize` (fast ones).
  foreach(label ${T_LABELS})
    if(label IN_LIST ADH_SANITIZED_LABELS)
      set_property(GLOBAL APPEND PROPERTY ADH_SANITIZED_TARGETS ${name})
      break()
    endif()
  endforeach()
endfunction()
set(ADH_SANITIZED_LABELS unit server eos sanitize)

# Adds every sub-folder of the calling folder that has a CMakeLists.txt (one per module),
# except those named in ADH_SKIP_MODULES.
function(adh_add_module_subdirectories)
  file(GLOB _subdirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
  foreach(sub ${_subdirs})
    get_filename_component(_name ${sub} NAME)
    if(IS_DIRECTORY ${sub} AND EXISTS ${sub}/CMakeLists.txt AND NOT _name IN_LIST ADH_SKIP_MODULES)
      add_subdirectory(${sub})
    endif()
  endforeach()
endfunction()

# What the daemon and client tests share: tests/support/CMakeLists.txt.
add_subdirectory(support)

# Each test folder may hold sub-folders (one per module) with their own CMakeLists.txt.
foreach(dir unit physics server client deploy api)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# What the sanitizer run builds: `cmake --build DIR --target adh_sanitized_tests` (and adhpackd).
get_property(_sanitized GLOBAL PROPERTY ADH_SANITIZED_TARGETS)
add_custom_target(adh_sanitized_tests DEPENDS ${_sanitized})

# libFuzzer targets (clang only; tests/fuzz/run.sh builds and runs them, .ci/run calls it).
option(ADH_FUZZ "Build the libFuzzer targets of tests/fuzz (needs CMAKE_CXX_COMPILER=clang++)" OFF)
if(ADH_FUZZ)
  add_subdirectory(fuzz)
endif()

# Benchmarks are built, never run by ctest.
find_package(benchmark QUIET)
if(benchmark_FOUND AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
