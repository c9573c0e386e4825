#pragma once
#include "rbc/config.hpp"

namespace rbc::shapegen {
// Every shapegen config key, its unit, default and check (shown by --help).
const config::Schema& schema();
}  // namespace rbc::shapegen
