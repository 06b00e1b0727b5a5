#pragma once

#include <string_view>

namespace horizon {

// The project version from CMake (project(... VERSION ...)).
std::string_view version();

}  // namespace horizon
