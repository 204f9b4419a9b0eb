// MessageOf: the message of the exception a callable throws, so tests can
// check that errors name the field and the value. A missing exception or one
// of another type is a test failure (and returns "").
#pragma once

#include <gtest/gtest.h>

#include <exception>
#include <string>

namespace uavrelay::test {

template <typename E = std::exception, typename F>
std::string MessageOf(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (...) {
    std::string what = "(not a std::exception)";
    try {
      throw;
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    ADD_FAILURE() << "wrong exception type: " << what;
    return "";
  }
  ADD_FAILURE() << "no exception";
  return "";
}

}  // namespace uavrelay::test
