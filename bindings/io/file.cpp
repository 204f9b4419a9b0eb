// uavrelay._core.write_file_atomic: the library's one atomic file writer
// (cpp/include/uavrelay/io/file.hpp) for the Python package's JSON, CSV and
// report files, so C++ and Python writes fail the same way with the same
// message ("<path>: cannot write: No space left on device").
#include "uavrelay/io/file.hpp"

#include <string>

#include "bindings.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {

void RegisterFile(py::module_& m) {
  m.def(
      "write_file_atomic",
      [](py::handle path, py::handle data) {
        const std::string target = py::str(py::module_::import("os").attr("fspath")(path));
        std::string bytes;
        if (py::isinstance<py::bytes>(data)) {
          bytes = data.cast<std::string>();
        } else if (py::isinstance<py::str>(data)) {
          bytes = data.cast<std::string>();  // UTF-8
        } else if (py::isinstance<py::bytearray>(data) || py::isinstance<py::memoryview>(data)) {
          bytes = py::module_::import("builtins").attr("bytes")(data).cast<std::string>();
        } else {
          throw py::type_error("data: expected bytes or str, got " +
                               std::string(py::str(py::type::of(data).attr("__name__"))));
        }
        py::gil_scoped_release release;
        WriteFileAtomically(target, bytes);
      },
      py::arg("path"), py::arg("data"),
      "Write data (bytes, or str as UTF-8) to path so that a reader sees the old file or the "
      "new one, never a part: a temporary file in the same folder, written, fsync'ed and "
      "renamed over path. uavrelay.Error names the path and the cause on failure "
      "(io/file.hpp).");
}

}  // namespace uavrelay::bindings
