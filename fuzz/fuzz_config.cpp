// libFuzzer target (issue #13): the TOML config loader with --set overrides. Input: a TOML text,
// then, after a line "---", one override (key=value) per line. Every input must give a Config or
// a config::ConfigError / std::exception, never a crash; a loaded Config must round-trip through
// its own TOML.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "rbc/config.hpp"
#include "schema.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string in(reinterpret_cast<const char*>(data), size);
  const size_t cut = in.find("\n---\n");
  const std::string toml = in.substr(0, cut);
  std::vector<std::string> overrides;
  if (cut != std::string::npos) {
    std::istringstream rest(in.substr(cut + 5));
    for (std::string line; std::getline(rest, line);) overrides.push_back(line);
  }
  try {
    auto c = rbc::config::Config::from_string(rbc::shapegen::schema(), toml, "fuzz");
    c.apply_overrides(overrides);
    const auto again = rbc::config::Config::from_string(rbc::shapegen::schema(), c.to_toml(), "round trip");
    if (again.to_toml() != c.to_toml()) __builtin_trap();  // the echo of a config must reload as itself
  } catch (const std::exception&) {
  }
  return 0;
}
