#pragma once
// Readable TOML config files with a schema: every key has a type, a unit, a help text and a
// check. Loading validates everything: an unknown key is an error listing the valid keys; a
// bad value names the file, the key, what was expected and what was found. Command-line
// overrides ("key=value") go through the same checks. The resolved config is printed back as
// TOML into every output file.
#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace rbc::config {

using Value = std::variant<double, std::int64_t, std::string, bool>;
enum class Type { real, integer, string, boolean };

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A check returns an empty string when the value is fine, else what was expected.
using Check = std::function<std::string(const Value&)>;

struct KeySpec {
  std::string key;  // dotted path: "membrane.K_S" is [membrane] K_S = ...
  Type type;
  Value default_value;
  std::string unit;  // as the researcher writes it ("N/m", "um", "" for none)
  std::string help;
  Check check;                       // may be empty
  std::vector<std::string> choices;  // string keys: the only valid values
};

// Common checks.
Check positive();
Check non_negative();
Check in_range(double lo, double hi, bool lo_inclusive, bool hi_inclusive);
Check at_least(std::int64_t n);

class Schema {
 public:
  Schema& add(KeySpec spec);
  const KeySpec* find(const std::string& key) const;
  const std::vector<KeySpec>& keys() const { return keys_; }
  std::string valid_keys() const;  // comma-separated
  std::string help_text() const;   // one line per key: key, type, default, unit, help

 private:
  std::vector<KeySpec> keys_;
};

class Config {
 public:
  // Defaults, then the file (if path is non-empty), then overrides "key=value" in order.
  static Config load(const Schema& schema, const std::string& path,
                     const std::vector<std::string>& overrides);
  // A config from a TOML string (used when reading the config echoed in an output file).
  static Config from_string(const Schema& schema, const std::string& toml_text,
                            const std::string& source_name);

  // Applies "key=value" overrides (validated like file entries). A value holding a line break
  // is refused (TOML would read what follows it as another key, silently).
  void apply_overrides(const std::vector<std::string>& overrides);
  // Sets one key as a program's own resolution of it (a path made absolute), validated like a
  // file entry; `why` names the step in an error.
  void resolve(const std::string& key, const Value& v, const std::string& why) { set(key, v, why); }
  // Whether the key was given in the file or by --set (not a default, not resolved).
  bool is_set(const std::string& key) const { return given_.count(key) > 0; }

  double real(const std::string& key) const;
  std::int64_t integer(const std::string& key) const;
  const std::string& string(const std::string& key) const;
  bool boolean(const std::string& key) const;

  // Resolved config as TOML (all keys, grouped by table).
  std::string to_toml() const;
  // The keys, other than those starting with `skip_prefix`, whose values differ from other's,
  // each as "key = this value (other: that value)"; empty when the two agree.
  std::vector<std::string> differences(const Config& other, const std::string& skip_prefix) const;
  // "key=value" (value in TOML syntax, exact) for every key starting with prefix: to apply this
  // config's values of those keys to another as overrides.
  std::vector<std::string> overrides_for(const std::string& prefix) const;
  const std::string& source() const { return source_; }

 private:
  void set(const std::string& key, const Value& v, const std::string& where);
  const Value& get(const std::string& key) const;
  const Schema* schema_ = nullptr;
  std::map<std::string, Value> values_;
  std::set<std::string> given_;  // keys from the file or --set
  std::string source_;
};

}  // namespace rbc::config
