// uavrelay._core.FolderLock and FolderBusyError: one writer per folder
// (cpp/include/uavrelay/io/folder_lock.hpp), for the sweep's experiment
// folder; the Trainer takes its run folder's lock itself.
#include "uavrelay/io/folder_lock.hpp"

#include <memory>
#include <string>

#include "bindings.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {

namespace {

py::object HolderDict(const std::optional<LockHolder>& h) {
  if (!h) return py::none();
  py::dict d;
  d["host"] = h->host;
  d["pid"] = h->pid;
  d["started"] = h->started;
  d["command"] = h->command;
  return std::move(d);
}

}  // namespace

void RegisterFolderLock(py::module_& m) {
  py::register_exception<FolderBusyError>(m, "FolderBusyError", m.attr("Error"));
  m.attr("LOCK_FILE") = kLockFile;
  py::class_<FolderLock>(m, "FolderLock", R"doc(
FolderLock(folder, command="") takes the advisory lock FOLDER/.lock (flock),
recording host, pid, start time and command ("" records this process's
command line); FolderBusyError naming the holder's host and pid when
another writer holds it. A lock left by a killed process is taken over:
taken_over is then the dict it named, taken_over_message says so.
release() (or leaving a with block) removes the file and frees the lock.)doc")
      .def(py::init([](py::handle folder, const std::string& command) {
             const std::string f = py::str(py::module_::import("os").attr("fspath")(folder));
             py::gil_scoped_release release;
             return std::make_unique<FolderLock>(f, command);
           }),
           py::arg("folder"), py::arg("command") = "")
      .def("release", &FolderLock::Release, "Remove the lock file and free the lock.")
      .def_property_readonly("held", &FolderLock::held)
      .def_property_readonly("path", &FolderLock::path)
      .def_property_readonly("folder", &FolderLock::folder)
      .def_property_readonly("taken_over",
                             [](const FolderLock& l) { return HolderDict(l.taken_over()); })
      .def_property_readonly("taken_over_message", &FolderLock::TakenOverMessage)
      .def(
          "__enter__", [](FolderLock& l) -> FolderLock& { return l; },
          py::return_value_policy::reference)
      .def("__exit__", [](FolderLock& l, py::args) { l.Release(); });
}

}  // namespace uavrelay::bindings
