// uavrelay.MapCompressor: coverage-map compression and the E-TD3 map stack.
#include "uavrelay/pca/map_compressor.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "bindings.hpp"
#include "int_arg.hpp"
#include "pca/map_arrays.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {
namespace {

constexpr double kDefaultVariance = 0.995;  // the paper's 99.5%

// The default of `variance`: 0.995 unless n_components or fraction is given.
// A unique object, so that an explicit variance=0.995 stays distinguishable.
const py::object& VarianceDefault() {
  static const py::object* sentinel =
      new py::object(py::module_::import("builtins").attr("object")());
  return *sentinel;
}

std::string ToPath(py::handle path) {
  return py::str(py::module_::import("os").attr("fspath")(path));
}

py::tuple Shape(std::pair<int, int> s) { return py::make_tuple(s.first, s.second); }

MapCompressor Make(const IntArg& grid, const std::string& mode,
                   const std::optional<IntArg>& n_components_arg, py::object variance,
                   std::optional<double> fraction, const IntArg& stack_depth,
                   const IntArg& fit_batch_maps) {
  const std::optional<int> n_components = OptionalAs<int>(n_components_arg, "n_components");
  MapCompressorOptions o;
  o.mode = ParseCompressionMode(mode);
  o.pca = PcaOptions{};  // not the 0.995 of MapCompressorOptions
  o.pca.n_components = n_components;
  o.pca.fraction = fraction;
  if (variance.is(VarianceDefault())) {
    if (!n_components && !fraction) o.pca.variance = kDefaultVariance;
  } else if (!variance.is_none()) {
    o.pca.variance = variance.cast<double>();
  }
  o.stack_depth = stack_depth.As<int>("stack_depth");
  o.fit_batch_maps = fit_batch_maps.As<int>("fit_batch_maps");
  return MapCompressor(grid.As<int>("grid"), o);
}

}  // namespace

void RegisterMapCompressor(py::module_& m) {
  py::class_<MapCompressor>(m, "MapCompressor", R"doc(
Coverage-map compression with incremental PCA, and the E-TD3 map stack
(paper section III, Fig. 3, Fig. 5, Algorithm 1).

mode "rows": a (G, G) map is G samples of G features; its image is the
(G, k) score matrix. mode "maps": a map is one sample of G^2 features; its
k scores fill a (G, ceil(k / G)) image column by column (score s at row
s % G, column s // G), zero-padded.

Select the kept components with at most one of n_components, variance
(default 0.995, the paper's 99.5%, unless n_components or fraction is given;
None keeps the whole basis) or fraction (of the features). observe() collects
maps and partial-fits every fit_batch_maps maps (Algorithm 1); fit_batch()
fits a batch at once (warm-up). push() compresses a map into the history and
returns the last stack_depth images side by side, oldest on the left (the
first push after reset_history() fills every slot). freeze() fixes the
component count, hence the image shape.)doc")
      .def(py::init(&Make), py::arg("grid"), py::arg("mode") = "rows",
           py::arg("n_components") = py::none(),
           py::arg_v("variance", VarianceDefault(),
                     "0.995 (None when n_components or fraction is given)"),
           py::arg("fraction") = py::none(), py::arg("stack_depth") = 4,
           py::arg("fit_batch_maps") = 100)
      .def_property_readonly("grid", &MapCompressor::grid)
      .def_property_readonly(
          "mode",
          [](const MapCompressor& c) { return std::string(CompressionModeName(c.options().mode)); })
      .def_property_readonly("stack_depth",
                             [](const MapCompressor& c) { return c.options().stack_depth; })
      .def_property_readonly("fit_batch_maps",
                             [](const MapCompressor& c) { return c.options().fit_batch_maps; })
      .def_property_readonly("fitted", &MapCompressor::fitted)
      .def_property_readonly("frozen", [](const MapCompressor& c) { return c.pca().frozen(); })
      .def_property_readonly("pending", &MapCompressor::pending,
                             "Maps collected by observe() since the last fit.")
      .def_property_readonly(
          "image_shape", [](const MapCompressor& c) { return Shape(c.image_shape()); },
          "(rows, cols) of one compressed map; NotFittedError before the first fit.")
      .def_property_readonly(
          "stack_shape", [](const MapCompressor& c) { return Shape(c.stack_shape()); },
          "(rows, cols) of push()'s stack: (G, stack_depth * image cols).")
      .def_property_readonly(
          "n_components",
          [](const MapCompressor& c) -> std::optional<int> {
            if (!c.fitted()) return std::nullopt;
            return c.pca().n_components();
          },
          "Components kept (None before the first fit).")
      .def_property_readonly(
          "pca", [](const MapCompressor& c) { return PcaToPython(c.pca()); },
          "A copy of the IncrementalPCA as it is now (changing it does not change the "
          "compressor).")
      .def(
          "observe",
          [](MapCompressor& c, py::handle map_in) {
            const FloatArray map = ToFloatArray(map_in, "map", 2);
            py::gil_scoped_release release;  // may partial-fit
            return c.Observe(AsMatrix(map));
          },
          py::arg("map"),
          "Collect a (G, G) map (dBm); partial-fit when fit_batch_maps are pending. "
          "Returns True when it fitted.")
      .def("flush_pending", &MapCompressor::FlushPending, py::call_guard<py::gil_scoped_release>(),
           "Partial-fit the pending maps now; returns True when it fitted.")
      .def(
          "fit_batch",
          [](MapCompressor& c, py::handle maps_in) {
            const std::vector<RowMatrixXf> maps = ToMapList(maps_in, "maps");
            py::gil_scoped_release release;
            c.FitBatch(maps);
          },
          py::arg("maps"), "Partial-fit an (n, G, G) array or a list of (G, G) maps at once.")
      .def(
          "compress",
          [](const MapCompressor& c, py::handle map_in) {
            const FloatArray map = ToFloatArray(map_in, "map", 2);
            return ToFloatNumpy(c.Compress(AsMatrix(map)));
          },
          py::arg("map"), "The float32 image (image_shape) of a (G, G) map.")
      .def(
          "decompress",
          [](const MapCompressor& c, py::handle image_in) {
            const FloatArray image = ToFloatArray(image_in, "image", 2);
            return ToFloatNumpy(c.Decompress(AsMatrix(image)));
          },
          py::arg("image"), "The reconstructed (G, G) map in dBm (float32).")
      .def("reset_history", &MapCompressor::ResetHistory,
           "Forget the history; the next push() fills every slot.")
      .def(
          "push",
          [](MapCompressor& c, py::handle map_in) {
            const FloatArray map = ToFloatArray(map_in, "map", 2);
            return ToFloatNumpy(c.Push(AsMatrix(map)));
          },
          py::arg("map"),
          "Compress a map into the history; returns a copy of the stack "
          "(oldest image on the left, this map's on the right).")
      .def_property_readonly(
          "stack", [](const MapCompressor& c) { return ToFloatNumpy(c.stack()); },
          "A copy of the last stack (shape (0, 0) after reset_history()).")
      .def("freeze", &MapCompressor::Freeze,
           "Fix the component count (and the image shape); fitting continues.")
      .def(
          "save", [](const MapCompressor& c, py::handle path) { c.Save(ToPath(path)); },
          py::arg("path"), "Write options and PCA state to a versioned file (atomically).")
      .def_static(
          "load", [](py::handle path) { return MapCompressor::Load(ToPath(path)); },
          py::arg("path"), "Read a file written by save(); uavrelay.Error for bad files.")
      .def("__repr__", [](const MapCompressor& c) {
        std::string s = "MapCompressor(grid=" + std::to_string(c.grid()) + ", mode='" +
                        CompressionModeName(c.options().mode) + "'";
        if (c.fitted()) {
          s += ", n_components=" + std::to_string(c.pca().n_components()) + ", image_shape=(" +
               std::to_string(c.image_shape().first) + ", " +
               std::to_string(c.image_shape().second) + ")";
        } else {
          s += ", not fitted";
        }
        return s + ")";
      });
}

}  // namespace uavrelay::bindings
