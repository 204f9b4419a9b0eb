// uavrelay.coverage_map, uavrelay.coverage_summary, the SIMD switch
// (uavrelay.simd_kernel, uavrelay.set_simd) and the BLAS kernels
// (uavrelay.blas_core).
#include "uavrelay/coverage/coverage.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <stdexcept>

#include "bindings.hpp"
#include "convert.hpp"
#include "int_arg.hpp"
#include "uavrelay/runtime.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {

py::dict CoverageSummaryDict(const CoverageSummary& s) {
  // Interned keys: every environment step's info holds one of these dicts.
  static const py::handle kMean = InternKey("mean_power_dbm");
  static const py::handle kTotal = InternKey("total_power_dbm");
  static const py::handle kCovered = InternKey("covered_fraction");
  static const py::handle kMin = InternKey("min_dbm");
  static const py::handle kMax = InternKey("max_dbm");
  static const py::handle kThreshold = InternKey("threshold_dbm");
  py::dict d;
  SetKey(d, kMean, py::float_(s.mean_power_dbm));
  SetKey(d, kTotal, py::float_(s.total_power_dbm));
  SetKey(d, kCovered, py::float_(s.covered_fraction));
  SetKey(d, kMin, py::float_(s.min_dbm));
  SetKey(d, kMax, py::float_(s.max_dbm));
  SetKey(d, kThreshold, py::float_(s.threshold_dbm));
  return d;
}

void RegisterCoverage(py::module_& m) {
  m.def(
      "coverage_map",
      [](const Terrain& terrain, const RadioModel& radio, py::object uav_xyz, double tx_power_dbm,
         double rx_height_m, const std::string& link, const IntArg& num_threads) {
        CoverageOptions o;
        o.tx_power_dbm = tx_power_dbm;
        o.rx_height_m = rx_height_m;
        o.link = ParseLink(link);
        o.num_threads = num_threads.As<int>("num_threads");
        const std::vector<Point3> uavs = ToPoints(uav_xyz, "uav_xyz", /*allow_many=*/true);
        std::vector<float> map;
        {
          py::gil_scoped_release release;
          map = CoverageMap(terrain, radio, uavs, o);
        }
        py::array_t<float> out({terrain.rows(), terrain.cols()});
        std::copy(map.begin(), map.end(), out.mutable_data());
        return out;
      },
      py::arg("terrain"), py::arg("radio"), py::arg("uav_xyz"),
      py::arg("tx_power_dbm") = CoverageOptions{}.tx_power_dbm,
      py::arg("rx_height_m") = CoverageOptions{}.rx_height_m,
      py::arg("link") = LinkName(CoverageOptions{}.link), py::arg("num_threads") = 0,
      "Received power (dBm, float32 (rows, cols)) at every cell centre from a UAV at\n"
      "uav_xyz (m, grid frame, z above ground); an (n, 3) array gives the best server.");

  m.def(
      "coverage_defaults",
      [] {
        const CoverageOptions o;
        py::dict d;
        d["tx_power_dbm"] = o.tx_power_dbm;
        d["rx_height_m"] = o.rx_height_m;
        d["link"] = LinkName(o.link);
        return d;
      },
      "coverage_map's defaults: {'tx_power_dbm': 36.98 (Table 2), 'rx_height_m': 1.5, "
      "'link': 'uav'}.");

  m.def(
      "coverage_summary",
      [](py::array map_in, double threshold_dbm) {
        auto map = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(
            ToRealArray(map_in, "map_dbm"));
        if (!map) throw std::invalid_argument("map_dbm: must be a numeric array");
        std::vector<float> v(map.data(), map.data() + map.size());
        return CoverageSummaryDict(SummarizeCoverage(v, threshold_dbm));
      },
      py::arg("map_dbm"), py::arg("threshold_dbm") = -90.0,
      "Eq. 6 aggregated in linear power, and the covered fraction above threshold_dbm.");

  m.def(
      "simd_kernel", [] { return std::string(SimdKernel()); },
      "The coverage kernel in use: 'avx512', 'avx2' or 'scalar' (runtime.hpp).");
  m.def("blas_core", &BlasCore,
        "The OpenBLAS kernel set in use ('Haswell', 'SkylakeX', ...; runtime.hpp): picked by "
        "CPU, or by the OPENBLAS_CORETYPE environment variable; runs repeat bit for bit only "
        "with the same kernels.");
  m.def("simd_available", &SimdAvailable,
        "Whether this build and CPU can run the vectorised coverage kernels.");
  m.def(
      "set_simd",
      [](bool enabled) {
        const bool before = SimdEnabled();
        SetSimdEnabled(enabled);
        return before;
      },
      py::arg("enabled"),
      "Switch the vectorised coverage kernels on or off (maps are equal to one float32\n"
      "step either way); returns the previous setting. UAVRELAY_SIMD=off|avx2 in the\n"
      "environment sets the default.");
}

}  // namespace uavrelay::bindings
