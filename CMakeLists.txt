cmake_minimum_required(VERSION 3.20)
project(adhpack VERSION 0.1.0 LANGUAGES C CXX)  # C: FindHDF5 probes with a C compile

option(ADH_BUILD_SERVER "Build the adhpackd daemon" ON)
option(ADH_BUILD_CLIENT "Build the adhpack CLI client" ON)
option(ADH_BUILD_TESTS  "Build the tests and benchmarks" ON)
# HDF5 (snapshots) and voro++ (Voronoi φ) are required, not options: every deposition result
# carries both, and the scenes link them (common/CMakeLists.txt).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Code version recorded in every result's provenance (git describe when available).
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE ADH_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT ADH_GIT_DESCRIBE)
  set(ADH_GIT_DESCRIBE "nogit")
endif()
set(ADH_CODE_VERSION "${PROJECT_VERSION}+${ADH_GIT_DESCRIBE}")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic)
# CI builds both of its trees with this on (.ci/run): a new warning fails the change that brings it.
option(ADH_WARNINGS_AS_ERRORS "Fail the build on any compiler warning" OFF)
if(ADH_WARNINGS_AS_ERRORS)
  add_compile_options(-Werror)
endif()
# The engine is built where it runs (deploy/install-deps.sh + cmake): tuning for this CPU (AVX2/
# AVX-512, FMA) is 1.3x on the contact loop (docs/performance.md). A binary that must run on other
# machines (a shared install, a cluster of mixed CPUs) is built with -DADH_NATIVE=OFF, or with
# -DADH_MARCH=<the oldest CPU's level, e.g. x86-64-v3> (docs/lab-admin.md). No errno from sqrt: the
# engine never reads errno, and the check costs a branch per root in the contact loop.
option(ADH_NATIVE "Tune the build for this machine's CPU (-march=native)" ON)
set(ADH_MARCH "" CACHE STRING "Target this CPU level instead of this machine's (-march=VALUE, e.g. x86-64-v3); overrides ADH_NATIVE")
if(ADH_MARCH)
  add_compile_options(-march=${ADH_MARCH})
elseif(ADH_NATIVE)
  add_compile_options(-march=native)
endif()
add_compile_options(-fno-math-errno)

# GCC 12's libstdc++ std::string (operator+ and insert inlined at -O2/-O3) raises -Wrestrict false
# positives inside /usr/include/c++/12/bits/char_traits.h ("__builtin_memcpy accessing
# 9223372036854775810 or more bytes ... may overlap"; GCC bugs 105329, 105651). Turned off only for
# the targets that hit it (adh_api, adh_server, adhpack), only on GCC 12, so a real one elsewhere still shows.
function(adh_no_gcc12_restrict_false_positives target)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
     AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
endfunction()

add_subdirectory(common)
if(ADH_BUILD_SERVER OR ADH_BUILD_CLIENT OR ADH_BUILD_TESTS)
  add_subdirectory(net)  # Asio and Beast compiled once (net/CMakeLists.txt)
endif()
if(ADH_BUILD_SERVER)
  add_subdirectory(server)
endif()
if(ADH_BUILD_CLIENT AND EXISTS ${CMAKE_SOURCE_DIR}/client/CMakeLists.txt)
  add_subdirectory(client)
endif()
if(ADH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The project's own documentation, where deploy/adhpackd.service's Documentation= points.
install(FILES README.md ARCHITECTURE.md DESTINATION share/doc/adhpack)
install(DIRECTORY docs/ DESTINATION share/doc/adhpack/docs)
install(FILES deploy/adhpackd.example.json DESTINATION share/doc/adhpack/examples)
# The systemd unit, naming the installed binary and docs: deploy/adhpackd.service is written for
# the default prefix (/usr/local); at install time its paths become those of the prefix in use
# (cmake --install --prefix P gives P/bin/adhpackd). systemd reads PREFIX/lib/systemd/system for
# /usr/local and /usr; other prefixes copy or link it into /etc/systemd/system (docs/lab-admin.md).
install(CODE "
  file(READ \"${CMAKE_SOURCE_DIR}/deploy/adhpackd.service\" _unit)
  string(REPLACE \"/usr/local/\" \"\${CMAKE_INSTALL_PREFIX}/\" _unit \"\${_unit}\")
  file(WRITE \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/systemd/system/adhpackd.service\" \"\${_unit}\")
  message(STATUS \"Installing: \$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/systemd/system/adhpackd.service\")
")
