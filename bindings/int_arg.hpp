// Integer arguments of any size at the binding boundary.
//
// pybind11's own caster for `int`, `std::int64_t` or `std::uint64_t` rejects
// a Python integer beyond the C++ type (`Terrain.synthetic(cells=2**40)`,
// `env.reset(seed=2**70)`) as a mismatched overload: a TypeError
// "incompatible function arguments" that names neither the argument nor the
// range. Binding lambdas therefore take IntArg, which accepts every Python
// integer (int, bool, numpy integers, anything with __index__, but not
// floats or strings), and convert it with IntArg::As<T>("name"), which
// throws std::invalid_argument (ValueError) naming the argument, the value
// and the range of T. The documented ranges (cells >= 2, ...) stay the C++
// validators' business; As<T> only guarantees that the value reaches them.
#pragma once

#include <pybind11/pybind11.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace uavrelay::bindings {

class IntArg {
 public:
  IntArg() = default;
  explicit IntArg(pybind11::object value) : value_(std::move(value)) {}

  // The value as T; std::invalid_argument "name: must be an integer in
  // [min, max], got <value>" when it does not fit.
  template <typename T>
  T As(const std::string& name) const {
    static_assert(std::is_integral_v<T>, "IntArg::As<T>: T must be an integer type");
    namespace py = pybind11;
    int overflow = 0;  // -1 / +1: below / above the long long range
    const long long v = PyLong_AsLongLongAndOverflow(value_.ptr(), &overflow);
    bool fits = false;
    T out{};
    if (overflow == 0 && !PyErr_Occurred()) {
      if constexpr (std::is_signed_v<T>) {
        fits = v >= std::numeric_limits<T>::min() && v <= std::numeric_limits<T>::max();
      } else {
        fits = v >= 0 && static_cast<unsigned long long>(v) <= std::numeric_limits<T>::max();
      }
      out = static_cast<T>(v);
    } else if (overflow > 0 && std::is_unsigned_v<T>) {  // (2**63, 2**64) fits uint64
      const unsigned long long u = PyLong_AsUnsignedLongLong(value_.ptr());
      fits = !PyErr_Occurred() && u <= std::numeric_limits<T>::max();
      out = static_cast<T>(u);
    }
    PyErr_Clear();
    if (!fits) {
      throw std::invalid_argument(name + ": must be an integer in [" +
                                  std::to_string(std::numeric_limits<T>::min()) + ", " +
                                  std::to_string(std::numeric_limits<T>::max()) + "], got " +
                                  std::string(py::str(value_)));
    }
    return out;
  }

  const pybind11::object& value() const { return value_; }

 private:
  pybind11::object value_;  // a Python int (the result of __index__)
};

// An optional integer argument (None stays std::nullopt).
template <typename T>
std::optional<T> OptionalAs(const std::optional<IntArg>& arg, const std::string& name) {
  if (!arg) return std::nullopt;
  return arg->As<T>(name);
}

}  // namespace uavrelay::bindings

namespace pybind11::detail {

template <>
struct type_caster<uavrelay::bindings::IntArg> {
  PYBIND11_TYPE_CASTER(uavrelay::bindings::IntArg, const_name("int"));

  // Integers and objects with __index__ (numpy integers); not floats (2.5),
  // strings or None, which stay pybind's TypeError, as for `int`.
  bool load(handle src, bool /*convert*/) {
    if (!src || PyFloat_Check(src.ptr()) || !PyIndex_Check(src.ptr())) return false;
    object index = reinterpret_steal<object>(PyNumber_Index(src.ptr()));
    if (!index) {
      PyErr_Clear();
      return false;
    }
    value = uavrelay::bindings::IntArg(std::move(index));
    return true;
  }

  static handle cast(const uavrelay::bindings::IntArg& src, return_value_policy, handle) {
    return src.value().inc_ref();
  }
};

}  // namespace pybind11::detail
