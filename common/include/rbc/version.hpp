#pragma once
#include <string>

namespace rbc {
// "rbcflow 0.1.0 (git <describe>)": recorded in every output file.
const std::string& version_string();
}  // namespace rbc
