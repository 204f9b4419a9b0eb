// The key tables of the configuration (every key path, the sections, the
// extra sections), "did you mean" suggestions for unknown keys, and the
// text helpers of its messages.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>
#include <string_view>

#include "config/config_fields.hpp"
#include "config/yaml_field.hpp"
#include "uavrelay/config/config.hpp"

namespace uavrelay {

const std::vector<std::string>& ExtraConfigSections() {
  static const std::vector<std::string> sections = {"agent", "train"};
  return sections;
}

const std::vector<std::string>& ObservationModes() {
  static const std::vector<std::string> modes = {"raw", "pca", "pca_stack"};
  return modes;
}

const std::vector<std::string>& ObservationChannels() {
  static const std::vector<std::string> channels = {"coverage", "users",   "bs",
                                                    "uavs",     "terrain", "user_power"};
  return channels;
}

const std::vector<std::string>& ConfigKeyPaths() {
  static const std::vector<std::string> paths = [] {
    std::vector<std::string> out;
    config_internal::ForEachField([&](const char* path) { out.emplace_back(path); });
    return out;
  }();
  return paths;
}

namespace config_internal {
namespace {

const std::set<std::string>& FieldSet() {
  static const std::set<std::string> fields(ConfigKeyPaths().begin(), ConfigKeyPaths().end());
  return fields;
}
// Every proper prefix of a key path ("env", "env.grid", ...), and "" (root).
const std::set<std::string>& SectionSet() {
  static const std::set<std::string> sections = [] {
    std::set<std::string> out = {""};
    for (const std::string& p : ConfigKeyPaths()) {
      for (std::size_t dot = p.find('.'); dot != std::string::npos; dot = p.find('.', dot + 1)) {
        out.insert(p.substr(0, dot));
      }
    }
    return out;
  }();
  return sections;
}

}  // namespace

bool IsField(const std::string& path) { return FieldSet().count(path) > 0; }
bool IsSection(const std::string& path) { return SectionSet().count(path) > 0; }

// The keys, sections and extra sections, nearest first (yaml_field.hpp).
std::string Suggestion(const std::string& path) {
  static const std::vector<std::string> known = [] {
    std::vector<std::string> k(ConfigKeyPaths());
    for (const std::string& s : SectionSet()) {
      if (!s.empty()) k.push_back(s);
    }
    for (const std::string& s : ExtraConfigSections()) k.push_back(s);
    return k;
  }();
  return Suggestion(path, known);
}

// [-+]?[0-9]+
bool IsYamlInteger(std::string_view s) {
  std::size_t i = !s.empty() && (s[0] == '-' || s[0] == '+');
  if (i == s.size()) return false;
  for (; i < s.size(); ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
  }
  return true;
}

// YAML 1.2 core floats: [-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?
bool IsYamlReal(std::string_view s) {
  std::size_t i = !s.empty() && (s[0] == '-' || s[0] == '+');
  const auto digits = [&] {
    const std::size_t from = i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
    return i - from;
  };
  const std::size_t whole = digits();
  std::size_t fraction = 0;
  if (i < s.size() && s[i] == '.') {
    ++i;
    fraction = digits();
  }
  if (whole == 0 && fraction == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
    if (digits() == 0) return false;
  }
  return i == s.size();
}

std::string FormatYamlDouble(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof(buffer), v);  // shortest round trip
  std::string s(buffer, r.ptr);
  const std::size_t e = s.find('e');
  const std::string mantissa = s.substr(0, e);
  if (mantissa.find('.') == std::string::npos) s.insert(mantissa.size(), ".0");
  return s;
}

bool PlainSafe(const std::string& s) {
  if (s.empty()) return false;
  const char c0 = s[0];
  if (!((c0 >= 'a' && c0 <= 'z') || (c0 >= 'A' && c0 <= 'Z') || c0 == '/' || c0 == '_')) {
    return false;
  }
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '/' || c == '-';
    if (!ok) return false;
  }
  std::string lower;
  for (char c : s) lower += static_cast<char>(c >= 'A' && c <= 'Z' ? c + 32 : c);
  for (const char* word : {"true", "false", "yes", "no", "on", "off", "y", "n", "null"}) {
    if (lower == word) return false;
  }
  return true;
}

namespace {

// Length of the well-formed UTF-8 sequence at s[i] (1 to 4), 0 when the
// bytes there are not one (as strict as Python's decoder: no overlong
// forms, no surrogates, nothing above U+10FFFF).
std::size_t Utf8Length(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const unsigned char c = b(0);
  if (c < 0x80) return 1;
  const std::size_t n = c >= 0xc2 && c <= 0xdf   ? 2
                        : c >= 0xe0 && c <= 0xef ? 3
                        : c >= 0xf0 && c <= 0xf4 ? 4
                                                 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((b(k) >> 6) != 0x2) return 0;
  }
  if ((c == 0xe0 && b(1) < 0xa0) || (c == 0xed && b(1) >= 0xa0) || (c == 0xf0 && b(1) < 0x90) ||
      (c == 0xf4 && b(1) >= 0x90)) {
    return 0;
  }
  return n;
}

}  // namespace

bool IsUtf8(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = Utf8Length(s, i);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

std::string Printable(std::string_view s, std::size_t max_chars) {
  static const char* kHex = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    if (out.size() >= max_chars) return out + "...";
    const auto c = static_cast<unsigned char>(s[i]);
    const std::size_t n = Utf8Length(s, i);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else if (c >= 0x80 && n > 0) {
      out.append(s.substr(i, n));
      i += n;
      continue;
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
    }
    ++i;
  }
  return out;
}

}  // namespace config_internal
}  // namespace uavrelay
