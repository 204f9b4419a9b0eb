// Typed YAML scalar readers for the agents' and trainer's sections
// (yaml_fields.hpp).
#include "config/yaml_fields.hpp"

#include <algorithm>
#include <charconv>
#include <limits>

namespace uavrelay::rl::yaml_fields {

using config_internal::Printable;

namespace {
const std::string kIntTag = "tag:yaml.org,2002:int";
const std::string kFloatTag = "tag:yaml.org,2002:float";
}  // namespace

void Fail(const std::string& path, const std::string& what) {
  throw std::invalid_argument(Printable(path, 200) + ": " + what);
}

std::string Quote(const std::string& s) { return "'" + Printable(s, 60) + "'"; }

std::string Value::Describe() const {
  if (!node.IsDefined() || node.IsNull()) return "null";
  if (node.IsSequence()) return "a sequence";
  if (node.IsMap()) return "a mapping";
  return node.Tag() == "?" ? Quote(node.Scalar()) : "the string " + Quote(node.Scalar());
}

bool Value::Numeric() const {
  return node.IsScalar() &&
         (node.Tag() == "?" || node.Tag() == kIntTag || node.Tag() == kFloatTag);
}

namespace {


std::int64_t ReadInteger(const Value& v, std::int64_t lo, std::int64_t hi) {
  if (!v.Numeric() || !config_internal::IsYamlInteger(v.node.Scalar())) {
    Fail(v.path, "must be an integer, got " + v.Describe());
  }
  const std::string& s = v.node.Scalar();
  const char* first = s.data() + (s[0] == '+' ? 1 : 0);
  std::int64_t x = 0;
  const auto r = std::from_chars(first, s.data() + s.size(), x);
  if (r.ec != std::errc() || x < lo || x > hi) {
    Fail(v.path, "integer out of range, got " + Printable(s, 60));
  }
  return x;
}

}  // namespace

void Read(const Value& v, int& out) {
  out = static_cast<int>(ReadInteger(v, std::numeric_limits<int>::min(),
                                     std::numeric_limits<int>::max()));
}
void Read(const Value& v, std::int64_t& out) {
  out = ReadInteger(v, std::numeric_limits<std::int64_t>::min(),
                    std::numeric_limits<std::int64_t>::max());
}
void Read(const Value& v, std::uint64_t& out) {
  if (!v.Numeric() || !config_internal::IsYamlInteger(v.node.Scalar()) ||
      v.node.Scalar()[0] == '-') {
    Fail(v.path, "must be an integer >= 0, got " + v.Describe());
  }
  const std::string& s = v.node.Scalar();
  const char* first = s.data() + (s[0] == '+' ? 1 : 0);
  std::uint64_t x = 0;
  const auto r = std::from_chars(first, s.data() + s.size(), x);
  if (r.ec != std::errc()) Fail(v.path, "integer out of range, got " + Printable(s, 60));
  out = x;
}
void Read(const Value& v, double& out) {
  if (!v.Numeric()) Fail(v.path, "must be a number, got " + v.Describe());
  const std::string& s = v.node.Scalar();
  const std::size_t sign = !s.empty() && (s[0] == '-' || s[0] == '+');
  const std::string rest = s.substr(sign);
  if (rest == ".nan" || rest == ".NaN" || rest == ".NAN") {
    out = std::numeric_limits<double>::quiet_NaN();  // rejected by Validate
    return;
  }
  if (rest == ".inf" || rest == ".Inf" || rest == ".INF") {
    out = (s[0] == '-' ? -1.0 : 1.0) * std::numeric_limits<double>::infinity();
    return;
  }
  if (!config_internal::IsYamlReal(s)) Fail(v.path, "must be a number, got " + v.Describe());
  const char* first = s.data() + (s[0] == '+' ? 1 : 0);
  double x = 0.0;
  const auto r = std::from_chars(first, s.data() + s.size(), x);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) {
    Fail(v.path, "number out of range, got " + Printable(s, 60));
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
    Fail(v.path, "must be true or false, got " + v.Describe());
  }
}
void Read(const Value& v, std::string& out) {
  if (!v.node.IsScalar() || v.node.Scalar().empty()) {
    Fail(v.path, "must be a string, got " + v.Describe());
  }
  out = v.node.Scalar();
}
void Read(const Value& v, std::vector<int>& out) {
  if (!v.node.IsSequence()) Fail(v.path, "must be a sequence of integers, got " + v.Describe());
  std::vector<int> r;
  for (std::size_t i = 0; i < v.node.size(); ++i) {
    int x = 0;
    Read(Value{v.path + "[" + std::to_string(i) + "]", v.node[i]}, x);
    r.push_back(x);
  }
  out = std::move(r);
}

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace uavrelay::rl::yaml_fields
