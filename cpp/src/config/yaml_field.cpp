// The YAML value reader of every configuration section (yaml_field.hpp).
#include "config/yaml_field.hpp"

#include <algorithm>
#include <charconv>
#include <limits>
#include <set>
#include <stdexcept>
#include <string_view>

namespace uavrelay::config_internal {

namespace {

const std::string kIntTag = "tag:yaml.org,2002:int";
const std::string kFloatTag = "tag:yaml.org,2002:float";

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// The digits of a YAML integer scalar as an int64 in [lo, hi].
std::int64_t ReadInteger(const Value& v, std::int64_t lo, std::int64_t hi) {
  if (!v.Numeric() || !IsYamlInteger(v.node.Scalar())) {
    v.Fail("expected an integer, got " + v.Describe());
  }
  const std::string& s = v.node.Scalar();
  const char* first = s.data() + (s[0] == '+' ? 1 : 0);
  std::int64_t x = 0;
  const auto r = std::from_chars(first, s.data() + s.size(), x);
  if (r.ec != std::errc() || x < lo || x > hi) {
    v.Fail("integer out of range, got " + Printable(s, 60));
  }
  return x;
}

}  // namespace

std::string Origin::Where(const YAML::Mark& mark) const {
  if (!override.empty()) return " (in override '" + Printable(override, 200) + "')";
  const std::string name = Printable(source, 200);
  if (mark.is_null() || mark.line < 0) return name.empty() ? "" : " (" + name + ")";
  return " (" + (name.empty() ? "" : name + ", ") + "line " + std::to_string(mark.line + 1) +
         ", column " + std::to_string(mark.column + 1) + ")";
}

void Value::Fail(const std::string& what) const {
  throw std::invalid_argument(Printable(path, 200) + ": " + what +
                              (origin ? origin->Where(mark) : ""));
}

std::string Value::Describe() const {
  if (!node.IsDefined() || node.IsNull()) return "null";
  if (node.IsSequence()) return "a sequence";
  if (node.IsMap()) return "a mapping";
  const std::string text = "'" + Printable(node.Scalar(), 60) + "'";
  return node.Tag() == "?" ? text : "the string " + text;
}

bool Value::Numeric() const {
  return node.IsScalar() && (node.Tag() == "?" || node.Tag() == kIntTag || node.Tag() == kFloatTag);
}

Value Value::At(const YAML::Node& child, const std::string& child_path,
                const YAML::Mark& child_mark) const {
  return Value{child_path, child, origin, child_mark.is_null() ? mark : child_mark};
}

void Read(const Value& v, int& out) {
  out = static_cast<int>(
      ReadInteger(v, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
}

void Read(const Value& v, std::int64_t& out) {
  out = ReadInteger(v, std::numeric_limits<std::int64_t>::min(),
                    std::numeric_limits<std::int64_t>::max());
}

void Read(const Value& v, std::uint64_t& out) {
  if (!v.Numeric() || !IsYamlInteger(v.node.Scalar()) || v.node.Scalar()[0] == '-') {
    v.Fail("expected an integer >= 0, got " + v.Describe());
  }
  const std::string& s = v.node.Scalar();
  const char* first = s.data() + (s[0] == '+' ? 1 : 0);
  std::uint64_t x = 0;
  const auto r = std::from_chars(first, s.data() + s.size(), x);
  if (r.ec != std::errc()) v.Fail("integer out of range, got " + Printable(s, 60));
  out = x;
}

void Read(const Value& v, double& out) {
  if (!v.Numeric()) v.Fail("expected a number, got " + v.Describe());
  const std::string& s = v.node.Scalar();
  if (s == ".nan" || s == ".NaN" || s == ".NAN") {
    out = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  const std::size_t sign = !s.empty() && (s[0] == '-' || s[0] == '+');
  const std::string_view rest = std::string_view(s).substr(sign);
  if (rest == ".inf" || rest == ".Inf" || rest == ".INF") {
    out = s[0] == '-' ? -std::numeric_limits<double>::infinity()
                      : std::numeric_limits<double>::infinity();
    return;
  }
  if (!IsYamlReal(s)) v.Fail("expected a number, got " + v.Describe());
  const char* first = s.data() + (s[0] == '+' ? 1 : 0);
  double x = 0.0;
  const auto r = std::from_chars(first, s.data() + s.size(), x);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) {
    v.Fail("number out of range, got " + Printable(s, 60));
  }
  out = x;
}

void Read(const Value& v, bool& out) {
  const std::string s = v.node.IsScalar() ? v.node.Scalar() : "";
  if (v.Numeric() && (s == "true" || s == "True" || s == "TRUE")) {
    out = true;
  } else if (v.Numeric() && (s == "false" || s == "False" || s == "FALSE")) {
    out = false;
  } else {
    v.Fail("expected true or false, got " + v.Describe());
  }
}

void Read(const Value& v, std::string& out) {
  if (!v.node.IsScalar()) v.Fail("expected a string, got " + v.Describe());
  if (!IsUtf8(v.node.Scalar())) v.Fail("expected valid UTF-8, got " + v.Describe());
  out = v.node.Scalar();
}

void Read(const Value& v, NullableString<std::string> out) {
  if (v.node.IsNull()) {
    out.value.clear();
  } else {
    Read(v, out.value);
  }
}

void Read(const Value& v, std::vector<int>& out) {
  if (!v.node.IsSequence()) v.Fail("expected a sequence of integers, got " + v.Describe());
  std::vector<int> values;
  for (std::size_t i = 0; i < v.node.size(); ++i) {
    int x = 0;
    Read(v.At(v.node[i], v.path + "[" + std::to_string(i) + "]", v.node[i].Mark()), x);
    values.push_back(x);
  }
  out = std::move(values);
}

void Read(const Value& v, std::vector<std::string>& out) {
  if (!v.node.IsSequence()) v.Fail("expected a sequence of strings, got " + v.Describe());
  std::vector<std::string> values;
  for (std::size_t i = 0; i < v.node.size(); ++i) {
    std::string x;
    Read(v.At(v.node[i], v.path + "[" + std::to_string(i) + "]", v.node[i].Mark()), x);
    values.push_back(std::move(x));
  }
  out = std::move(values);
}

void Read(const Value& v, std::array<double, 2>& out) {
  if (!v.node.IsSequence() || v.node.size() != 2) {
    v.Fail("expected null or a sequence of 2 numbers, got " + v.Describe() +
           (v.node.IsSequence() ? " of " + std::to_string(v.node.size()) : ""));
  }
  for (std::size_t i = 0; i < 2; ++i) {
    Read(v.At(v.node[i], v.path + "[" + std::to_string(i) + "]", v.node[i].Mark()), out[i]);
  }
}

std::vector<Entry> Entries(const Value& v) {
  std::vector<Entry> entries;
  std::set<std::string> seen;
  const std::string prefix = v.path.empty() ? "" : v.path + ".";
  for (const auto& kv : v.node) {
    const YAML::Mark key_mark = kv.first.Mark();
    if (!kv.first.IsScalar() || kv.first.Scalar().empty()) {
      v.At(kv.first, v.path.empty() ? "config" : v.path, key_mark)
          .Fail("keys must be non-empty strings, got " + v.At(kv.first, "", key_mark).Describe());
    }
    const std::string& name = kv.first.Scalar();
    const bool plain = kv.first.Tag() == "?";
    const Value child = v.At(kv.second, prefix + name, key_mark);
    if (!(name == "<<" && plain) && !seen.insert(name).second) child.Fail("duplicate key");
    entries.push_back(Entry{name, plain, child});
  }
  return entries;
}

std::string Suggestion(const std::string& path, const std::vector<std::string>& known) {
  std::string best;
  std::size_t best_distance = 3;
  for (const std::string& k : known) {
    if (k.size() > path.size() + 2 || path.size() > k.size() + 2) continue;
    const std::size_t d = EditDistance(path, k);
    if (d < best_distance) best_distance = d, best = k;
  }
  if (!best.empty()) return " (did you mean " + best + "?)";
  const std::string leaf = path.substr(path.rfind('.') + 1);
  std::vector<std::string> same_leaf;
  for (const std::string& k : known) {
    if (k.substr(k.rfind('.') + 1) == leaf) same_leaf.push_back(k);
  }
  if (same_leaf.empty() || same_leaf.size() > 3) return "";
  std::string list = same_leaf[0];
  for (std::size_t i = 1; i < same_leaf.size(); ++i) list += " or " + same_leaf[i];
  return " (did you mean " + list + "?)";
}

}  // namespace uavrelay::config_internal
