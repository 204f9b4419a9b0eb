// What the bad-input tests of the modules share (tests/cpp/<module>/
// *_bad_input_test.cpp): non-finite values and small file helpers.
#pragma once

#include <fstream>
#include <iterator>
#include <limits>
#include <string>

namespace uavrelay::test {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

inline bool Contains(const std::string& text, const std::string& word) {
  return text.find(word) != std::string::npos;
}

inline void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace uavrelay::test
