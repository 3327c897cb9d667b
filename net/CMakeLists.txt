# adh_net: Boost.Asio and Boost.Beast compiled once, in one translation unit, instead of in every
# file that includes them (Boost's separate compilation). The daemon, the client and the tests that
# speak HTTP link it; its definitions travel with it, so every translation unit that includes Asio
# or Beast sees the same configuration (mixing header-only and separate compilation in one binary
# would define the same functions twice). docs/performance.md has the build times before and after.
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL REQUIRED)
add_library(adh_net STATIC boost_net.cpp)
target_link_libraries(adh_net PUBLIC Boost::headers OpenSSL::SSL OpenSSL::Crypto Threads::Threads)
target_compile_definitions(adh_net PUBLIC BOOST_ASIO_SEPARATE_COMPILATION BOOST_BEAST_SEPARATE_COMPILATION
                                          BOOST_ASIO_NO_DEPRECATED)
