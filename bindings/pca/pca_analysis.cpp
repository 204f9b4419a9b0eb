// uavrelay.pca_variance_curve and uavrelay.reconstruction_mae_db (the
// paper's Fig. 3 and Fig. 5).
#include "uavrelay/pca/pca_analysis.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <vector>

#include "bindings.hpp"
#include "pca/map_arrays.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {
namespace {

py::array_t<double> ToNumpy(const std::vector<double>& v) {
  py::array_t<double> out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

}  // namespace

void RegisterPcaAnalysis(py::module_& m) {
  m.def(
      "pca_variance_curve",
      [](py::handle maps_in, const std::string& mode) {
        const CompressionMode parsed = ParseCompressionMode(mode);
        const std::vector<RowMatrixXf> maps = ToMapList(maps_in, "maps");
        VarianceCurve curve;
        {
          py::gil_scoped_release release;
          curve = PcaVarianceCurve(maps, parsed);
        }
        py::dict d;
        d["fraction"] = ToNumpy(curve.fraction);
        d["cumulative_variance"] = ToNumpy(curve.cumulative_variance);
        return d;
      },
      py::arg("maps"), py::arg("mode") = "rows",
      "Cumulative explained variance against the fraction of features kept (Fig. 3):\n"
      "a PCA without selection fitted on (n, G, G) maps; returns {'fraction': k / n_features,\n"
      "'cumulative_variance': sum of the first k explained-variance ratios} for k = 1 .. n.");

  m.def(
      "reconstruction_mae_db",
      [](const MapCompressor& compressor, py::handle maps_in) {
        const std::vector<RowMatrixXf> maps = ToMapList(maps_in, "maps");
        std::vector<double> mae;
        {
          py::gil_scoped_release release;
          mae = ReconstructionMaeDb(compressor, maps);
        }
        return ToNumpy(mae);
      },
      py::arg("compressor"), py::arg("maps"),
      "Mean absolute error (dB) between each map and decompress(compress(map)) (Fig. 5).");
}

}  // namespace uavrelay::bindings
