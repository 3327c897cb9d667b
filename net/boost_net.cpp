// The one translation unit that compiles Boost.Asio (with its SSL layer) and Boost.Beast, for
// every target that links adh_net (net/CMakeLists.txt says why).
#include <boost/asio/impl/src.hpp>
#include <boost/asio/ssl/impl/src.hpp>
#include <boost/beast/src.hpp>
