# The built `adhpack` binary against a real `adhpackd serve` on loopback.
if(TARGET adhpack AND TARGET adhpackd)
  find_package(Boost 1.74 REQUIRED)
  adh_add_gtest(client_cli_test
    SOURCES cli_test.cpp
    LIBS nlohmann_json::nlohmann_json Boost::headers
    LABELS client
    TIMEOUT 180)
  target_compile_definitions(client_cli_test PRIVATE
    ADHPACKD_PATH="$<TARGET_FILE:adhpackd>" ADHPACK_PATH="$<TARGET_FILE:adhpack>" BOOST_ASIO_NO_DEPRECATED
    ADH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(client_cli_test adhpackd adhpack)
endif()

# deploy/quickstart.sh on the binaries of this tree, beside a busy port (tens of seconds).
if(TARGET adhpack AND TARGET adhpackd)
  adh_add_gtest(deploy_quickstart_test
    SOURCES quickstart_test.cpp
    LIBS nlohmann_json::nlohmann_json Boost::headers
    LABELS client
    TIMEOUT 600)
  target_compile_definitions(deploy_quickstart_test PRIVATE BOOST_ASIO_NO_DEPRECATED
    ADHPACKD_PATH="$<TARGET_FILE:adhpackd>" ADHPACK_PATH="$<TARGET_FILE:adhpack>"
    ADH_SOURCE_DIR="${CMAKE_SOURCE_DIR}" ADH_BINARY_DIR="${CMAKE_BINARY_DIR}")
  add_dependencies(deploy_quickstart_test adhpackd adhpack)
endif()

# Results exchange between two real daemons (export, import, refusals, adhpackd run --out).
if(TARGET adhpack AND TARGET adhpackd)
  find_package(OpenSSL REQUIRED)
  adh_add_gtest(client_exchange_test
    SOURCES exchange_test.cpp
    LIBS nlohmann_json::nlohmann_json Boost::headers OpenSSL::Crypto
    LABELS client
    TIMEOUT 300)
  target_compile_definitions(client_exchange_test PRIVATE BOOST_ASIO_NO_DEPRECATED
    ADHPACKD_PATH="$<TARGET_FILE:adhpackd>" ADHPACK_PATH="$<TARGET_FILE:adhpack>")
  add_dependencies(client_exchange_test adhpackd adhpack)
endif()

# https: the client and the daemon with a CA and certificate the test makes (openssl command).
if(TARGET adhpack AND TARGET adhpackd)
  adh_add_gtest(client_tls_test
    SOURCES tls_test.cpp
    LIBS nlohmann_json::nlohmann_json Boost::headers
    LABELS client
    TIMEOUT 180)
  target_compile_definitions(client_tls_test PRIVATE
    ADHPACKD_PATH="$<TARGET_FILE:adhpackd>" ADHPACK_PATH="$<TARGET_FILE:adhpack>" BOOST_ASIO_NO_DEPRECATED)
  add_dependencies(client_tls_test adhpackd adhpack)
endif()
