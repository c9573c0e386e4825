#include "rbc/config.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <toml++/toml.h>

namespace rbc::config {
namespace {

std::string type_name(Type t) {
  switch (t) {
    case Type::real: return "number";
    case Type::integer: return "integer";
    case Type::string: return "string";
    case Type::boolean: return "boolean";
  }
  return "?";
}

std::string show(const Value& v) {
  std::ostringstream s;
  s.precision(10);
  std::visit(
      [&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::string>) s << '"' << x << '"';
        else if constexpr (std::is_same_v<T, bool>) s << (x ? "true" : "false");
        else s << x;
      },
      v);
  return s.str();
}

// A TOML basic string: quotes, backslashes and control characters escaped, so that a value
// written by to_toml reads back as itself (fuzz_config: a value of five backslashes did not).
std::string toml_quote(const std::string& x) {
  std::string out = "\"";
  for (const char ch : x) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04X", c);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

double as_number(const Value& v) {
  if (auto d = std::get_if<double>(&v)) return *d;
  if (auto i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  return std::nan("");
}

// Converts a TOML node to a Value; nullopt for arrays/tables/dates.
std::optional<Value> from_node(const toml::node& n) {
  if (auto v = n.as_floating_point()) return Value{v->get()};
  if (auto v = n.as_integer()) return Value{static_cast<std::int64_t>(v->get())};
  if (auto v = n.as_string()) return Value{v->get()};
  if (auto v = n.as_boolean()) return Value{v->get()};
  return std::nullopt;
}

void flatten(const toml::table& t, const std::string& prefix,
             std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (const auto& [k, node] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (auto sub = node.as_table()) flatten(*sub, key, out);
    else out.emplace_back(key, &node);
  }
}

}  // namespace

Check positive() {
  return [](const Value& v) { return as_number(v) > 0 ? "" : std::string("a positive number"); };
}
Check non_negative() {
  return [](const Value& v) { return as_number(v) >= 0 ? "" : std::string("a number >= 0"); };
}
Check in_range(double lo, double hi, bool lo_inc, bool hi_inc) {
  return [=](const Value& v) {
    const double x = as_number(v);
    const bool ok = (lo_inc ? x >= lo : x > lo) && (hi_inc ? x <= hi : x < hi);
    if (ok) return std::string();
    std::ostringstream s;
    s << "a number in " << (lo_inc ? "[" : "(") << lo << ", " << hi << (hi_inc ? "]" : ")");
    return s.str();
  };
}
Check at_least(std::int64_t n) {
  return [=](const Value& v) {
    const auto* i = std::get_if<std::int64_t>(&v);
    return (i && *i >= n) ? std::string() : "an integer >= " + std::to_string(n);
  };
}

Schema& Schema::add(KeySpec spec) {
  keys_.push_back(std::move(spec));
  return *this;
}

const KeySpec* Schema::find(const std::string& key) const {
  for (const auto& k : keys_)
    if (k.key == key) return &k;
  return nullptr;
}

std::string Schema::valid_keys() const {
  std::string s;
  for (const auto& k : keys_) s += (s.empty() ? "" : ", ") + k.key;
  return s;
}

std::string Schema::help_text() const {
  std::ostringstream s;
  for (const auto& k : keys_) {
    s << "  " << k.key << " (" << type_name(k.type);
    if (!k.unit.empty()) s << ", " << k.unit;
    s << ") default " << show(k.default_value) << "\n      " << k.help;
    if (!k.choices.empty()) {
      s << " Choices:";
      for (const auto& c : k.choices) s << ' ' << c;
      s << '.';
    }
    s << '\n';
  }
  return s.str();
}

void Config::set(const std::string& key, const Value& raw, const std::string& where) {
  const KeySpec* spec = schema_->find(key);
  if (!spec)
    throw ConfigError(where + ": unknown key '" + key + "'; valid keys: " + schema_->valid_keys());
  Value v = raw;
  const auto fail = [&](const std::string& expected) {
    std::string unit = spec->unit.empty() ? "" : " (" + spec->unit + ")";
    throw ConfigError(where + ": key '" + key + "': expected " + expected + unit + ", got " +
                      show(raw));
  };
  switch (spec->type) {
    case Type::real:
      if (std::holds_alternative<std::int64_t>(v)) v = as_number(v);
      if (!std::holds_alternative<double>(v) || !std::isfinite(std::get<double>(v)))
        fail("a finite number");
      break;
    case Type::integer:
      // every integer key is used as an int (counts, indices): one that does not fit is refused,
      // not truncated (issue #13: mesh.nodes = 4294967896 ran with 600 nodes)
      if (!std::holds_alternative<std::int64_t>(v) || std::get<std::int64_t>(v) > std::numeric_limits<std::int32_t>::max() ||
          std::get<std::int64_t>(v) < std::numeric_limits<std::int32_t>::min())
        fail("an integer within +-2147483647");
      break;
    case Type::string:
      if (!std::holds_alternative<std::string>(v)) fail("a string");
      if (!spec->choices.empty()) {
        bool ok = false;
        for (const auto& c : spec->choices) ok = ok || c == std::get<std::string>(v);
        if (!ok) {
          std::string list;
          for (const auto& c : spec->choices) list += (list.empty() ? "" : ", ") + c;
          fail("one of: " + list);
        }
      }
      break;
    case Type::boolean:
      if (!std::holds_alternative<bool>(v)) fail("true or false");
      break;
  }
  if (spec->check) {
    const std::string expected = spec->check(v);
    if (!expected.empty()) fail(expected);
  }
  values_[key] = v;
}


Config Config::from_string(const Schema& schema, const std::string& text, const std::string& src) {
  Config c;
  c.schema_ = &schema;
  c.source_ = src;
  for (const auto& k : schema.keys()) c.values_[k.key] = k.default_value;
  toml::table t;
  try {
    t = toml::parse(text, src);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << src << ":" << e.source().begin.line << ":" << e.source().begin.column
      << ": config does not parse: " << e.description();
    throw ConfigError(s.str());
  }
  std::vector<std::pair<std::string, const toml::node*>> flat;
  flatten(t, "", flat);
  for (const auto& [key, node] : flat) {
    auto v = from_node(*node);
    if (!v) throw ConfigError(src + ": key '" + key + "': arrays and dates are not accepted here");
    c.set(key, *v, src);
    c.given_.insert(key);
  }
  return c;
}

Config Config::load(const Schema& schema, const std::string& path,
                    const std::vector<std::string>& overrides) {
  Config c;
  if (!path.empty()) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
      throw ConfigError(path + ": is a directory; expected a TOML config file");
    std::ifstream in(path);
    if (!in) throw ConfigError(path + ": cannot open config file");
    std::stringstream ss;
    ss << in.rdbuf();
    c = from_string(schema, ss.str(), path);
  } else {
    c = from_string(schema, "", "defaults");
  }
  c.apply_overrides(overrides);
  return c;
}

void Config::apply_overrides(const std::vector<std::string>& overrides) {
  for (const auto& o : overrides) {
    const std::string where = "command line override '" + o + "'";
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ConfigError(where + ": expected key=value");
    const std::string key = o.substr(0, eq), rhs = o.substr(eq + 1);
    if (rhs.find_first_of("\n\r") != std::string::npos)
      throw ConfigError("command line override of '" + key +
                        "': the value holds a line break; expected one value on one line (TOML would read what "
                        "follows the break as another key)");
    Value v;
    try {
      toml::table t = toml::parse("v = " + rhs);
      if (t.size() != 1) throw ConfigError(where + ": expected one value");
      auto parsed = from_node(*t.get("v"));
      if (!parsed) throw ConfigError(where + ": arrays and dates are not accepted here");
      v = *parsed;
    } catch (const toml::parse_error&) {
      v = rhs;  // a bare word: a string choice such as bending=published
    }
    set(key, v, where);
    given_.insert(key);
  }
}

const Value& Config::get(const std::string& key) const {
  auto it = values_.find(key);
  if (it == values_.end()) throw std::logic_error("config key not in schema: " + key);
  return it->second;
}

double Config::real(const std::string& key) const { return as_number(get(key)); }
std::int64_t Config::integer(const std::string& key) const { return std::get<std::int64_t>(get(key)); }
const std::string& Config::string(const std::string& key) const { return std::get<std::string>(get(key)); }
bool Config::boolean(const std::string& key) const { return std::get<bool>(get(key)); }

namespace {
// A value in TOML syntax that reads back to the same value (reals with 17 digits).
std::string toml_value(const Value& v) {
  if (auto d = std::get_if<double>(&v)) {
    std::ostringstream n;
    n.precision(17);
    n << *d;
    std::string t = n.str();
    if (t.find_first_of(".eEn") == std::string::npos) t += ".0";
    return t;
  }
  if (auto str = std::get_if<std::string>(&v)) return toml_quote(*str);
  return show(v);
}
}  // namespace

std::string Config::to_toml() const {
  std::map<std::string, std::vector<std::pair<std::string, Value>>> tables;
  for (const auto& [k, v] : values_) {
    const auto dot = k.rfind('.');
    tables[dot == std::string::npos ? "" : k.substr(0, dot)].emplace_back(
        dot == std::string::npos ? k : k.substr(dot + 1), v);
  }
  std::ostringstream s;
  for (const auto& [table, kv] : tables) {
    if (!table.empty()) s << "[" << table << "]\n";
    for (const auto& [k, v] : kv) s << k << " = " << toml_value(v) << "\n";
    s << "\n";
  }
  return s.str();
}

std::vector<std::string> Config::differences(const Config& other, const std::string& skip_prefix) const {
  std::vector<std::string> out;
  for (const auto& [k, v] : values_) {
    if (!skip_prefix.empty() && k.rfind(skip_prefix, 0) == 0) continue;
    const auto it = other.values_.find(k);
    if (it == other.values_.end()) out.push_back(k + " = " + toml_value(v) + " (other: not set)");
    else if (it->second != v) out.push_back(k + " = " + toml_value(v) + " (other: " + toml_value(it->second) + ")");
  }
  for (const auto& [k, v] : other.values_)
    if ((skip_prefix.empty() || k.rfind(skip_prefix, 0) != 0) && !values_.count(k))
      out.push_back(k + " not set (other: " + toml_value(v) + ")");
  return out;
}

std::vector<std::string> Config::overrides_for(const std::string& prefix) const {
  std::vector<std::string> out;
  for (const auto& [k, v] : values_)
    if (k.rfind(prefix, 0) == 0) out.push_back(k + "=" + toml_value(v));
  return out;
}

}  // namespace rbc::config
