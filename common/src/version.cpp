#include "horizon/common/version.hpp"

namespace horizon {

std::string_view version() {
  return HORIZON_VERSION;
}

}  // namespace horizon
