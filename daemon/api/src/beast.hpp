#pragma once

// Asio and Beast, for every file of the HTTP layer. Boost 1.74's
// boost/asio/awaitable.hpp uses std::exchange without including <utility>,
// which GCC 12's headers no longer bring in by accident: it comes first here.

// clang-format off
#include <utility>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
// clang-format on
