// uavrelay.Terrain: synthetic / from_array / from_file, numpy views.
#include "uavrelay/terrain/terrain.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <optional>
#include <stdexcept>

#include "bindings.hpp"
#include "convert.hpp"
#include "int_arg.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/terrain/raster_writer.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {
namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

py::array_t<float> ElevationView(const Terrain& t, py::handle owner) {
  // Read-only view on the terrain's storage, kept alive by `owner`.
  py::array_t<float> view({t.rows(), t.cols()}, t.elevation().data(), owner);
  py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return view;
}

py::array ForestView(const Terrain& t) {
  py::array_t<bool> out({t.rows(), t.cols()});
  auto r = out.mutable_unchecked<2>();
  for (int i = 0; i < t.rows(); ++i)
    for (int j = 0; j < t.cols(); ++j) r(i, j) = t.forest()[i * t.cols() + j] != 0;
  return out;
}

void Require2d(const py::array& a, const char* name) {
  if (a.ndim() != 2) {
    throw std::invalid_argument(std::string(name) + ": must be a 2-D array, got " +
                                std::to_string(a.ndim()) + " dimension(s)");
  }
}

Terrain FromArray(py::array elevation_in, double cell_size_m, std::optional<py::array> forest_in) {
  Require2d(elevation_in, "elevation");
  const char kind = elevation_in.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b') {
    throw std::invalid_argument("elevation: must be real numbers, got dtype " +
                                std::string(py::str(elevation_in.dtype())));
  }
  FloatArray elevation = FloatArray::ensure(elevation_in);
  if (!elevation) throw std::invalid_argument("elevation: must be numeric");
  const int rows = static_cast<int>(elevation.shape(0));
  const int cols = static_cast<int>(elevation.shape(1));
  std::vector<float> e(elevation.data(), elevation.data() + elevation.size());
  std::vector<std::uint8_t> f;
  if (forest_in && !forest_in->is_none()) {
    Require2d(*forest_in, "forest");
    if (forest_in->shape(0) != rows || forest_in->shape(1) != cols) {
      throw std::invalid_argument("forest: shape (" + std::to_string(forest_in->shape(0)) + ", " +
                                  std::to_string(forest_in->shape(1)) +
                                  ") differs from elevation's (" + std::to_string(rows) + ", " +
                                  std::to_string(cols) + ")");
    }
    const char forest_kind = forest_in->dtype().kind();
    if (forest_kind != 'f' && forest_kind != 'i' && forest_kind != 'u' && forest_kind != 'b') {
      throw std::invalid_argument("forest: must be boolean or numeric, got dtype " +
                                  std::string(py::str(forest_in->dtype())));
    }
    auto forest =
        py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(*forest_in);
    if (!forest) throw std::invalid_argument("forest: must be boolean or numeric");
    f.resize(forest.size());
    for (py::ssize_t k = 0; k < forest.size(); ++k) f[k] = forest.data()[k] != 0.0;
  }
  return Terrain::FromArray(std::move(e), rows, cols, cell_size_m, std::move(f));
}

}  // namespace

void RegisterTerrain(py::module_& m) {
  m.def(
      "terrain_defaults",
      [] {
        const TerrainFileOptions file;
        py::dict d;
        d["size_m"] = kDefaultTerrainSizeM;
        d["cells"] = kDefaultTerrainCells;
        d["relief_m"] = kDefaultReliefM;
        d["forest_fraction"] = kDefaultForestFraction;
        d["forest_classes"] = file.forest_classes;
        d["forest_resampling"] = file.forest_resampling;
        return d;
      },
      "Terrain.synthetic's and Terrain.from_file's defaults (size_m, cells, relief_m, "
      "forest_fraction, forest_classes, forest_resampling).");

  py::class_<Terrain>(m, "Terrain", R"doc(
Square metric terrain grid: elevation (float32, m), forest mask, cell size.

Grid frame: row 0 is the raster's first row (north for north-up rasters);
the centre of cell (i, j) is at x = (j + 0.5) * cell, y = (i + 0.5) * cell.
Build with Terrain.synthetic, Terrain.from_array or Terrain.from_file.)doc")
      .def_static(
          "synthetic",
          [](double size_m, const IntArg& cells, const IntArg& seed, double relief_m,
             double forest_fraction) {
            return Terrain::Synthetic(size_m, cells.As<int>("cells"),
                                      seed.As<std::uint64_t>("seed"), relief_m, forest_fraction);
          },
          py::arg("size_m") = kDefaultTerrainSizeM, py::arg("cells") = kDefaultTerrainCells,
          py::arg("seed") = 0, py::arg("relief_m") = kDefaultReliefM,
          py::arg("forest_fraction") = kDefaultForestFraction,
          "Seeded fractal terrain spanning [0, relief_m] with forest patches.")
      .def_static("from_array", &FromArray, py::arg("elevation"), py::arg("cell_size_m"),
                  py::arg("forest") = py::none(),
                  "Terrain from a square 2-D elevation array (m) and optional forest mask.")
      .def_static(
          "from_file",
          [](const std::string& dem_path, std::optional<std::string> forest_path, double size_m,
             const IntArg& cells, std::optional<std::array<double, 2>> center,
             bool center_is_lonlat, const std::vector<IntArg>& forest_classes,
             const std::string& forest_resampling, const IntArg& band) {
            TerrainFileOptions o;
            o.forest_path = forest_path.value_or("");
            o.size_m = size_m;
            o.cells = cells.As<int>("cells");
            o.center = center;
            o.center_is_lonlat = center_is_lonlat;
            o.forest_classes.clear();
            for (const IntArg& c : forest_classes) {
              o.forest_classes.push_back(c.As<int>("forest_classes"));
            }
            o.forest_resampling = forest_resampling;
            o.band = band.As<int>("band");
            py::gil_scoped_release release;
            return Terrain::FromFile(dem_path, o);
          },
          py::arg("dem_path"), py::arg("forest_path") = py::none(),
          py::arg("size_m") = TerrainFileOptions{}.size_m,
          py::arg("cells") = TerrainFileOptions{}.cells, py::arg("center") = py::none(),
          py::arg("center_is_lonlat") = TerrainFileOptions{}.center_is_lonlat,
          py::arg("forest_classes") = TerrainFileOptions{}.forest_classes,
          py::arg("forest_resampling") = TerrainFileOptions{}.forest_resampling,
          py::arg("band") = TerrainFileOptions{}.band,
          "Load a DEM (and optional forest raster) through GDAL onto a cells x cells grid.")
      .def_static(
          "file_bounds",
          [](const std::string& dem_path) {
            RasterBounds b;
            {
              py::gil_scoped_release release;
              b = Terrain::FileBounds(dem_path);
            }
            py::dict d;
            d["min_x"] = b.min_x;
            d["min_y"] = b.min_y;
            d["max_x"] = b.max_x;
            d["max_y"] = b.max_y;
            d["metres_per_unit"] = b.metres_per_unit;
            return d;
          },
          py::arg("dem_path"),
          "A DEM's data box in the CRS of the grids from_file cuts from it with a projected "
          "centre (dict: min_x, min_y, max_x, max_y, metres_per_unit).")
      .def_property_readonly(
          "elevation",
          [](py::object self) { return ElevationView(self.cast<const Terrain&>(), self); })
      .def_property_readonly("forest", &ForestView)
      .def_property_readonly("cell_size_m", &Terrain::cell_size_m)
      .def_property_readonly("size_m", &Terrain::size_m)
      .def_property_readonly("cells", &Terrain::cells)
      .def_property_readonly("shape",
                             [](const Terrain& t) { return py::make_tuple(t.rows(), t.cols()); })
      .def_property_readonly("crs_wkt", [](const Terrain& t) { return t.georeference().crs_wkt; })
      .def_property_readonly("origin",
                             [](const Terrain& t) -> py::object {
                               if (!t.georeference().known) return py::none();
                               return py::make_tuple(t.georeference().origin_x,
                                                     t.georeference().origin_y);
                             })
      .def(
          "ground_at",
          [](const Terrain& t, double x, double y) {
            // GroundAt is the unchecked hot path; NaN would index out of bounds.
            RequireFinite("x", x);
            RequireFinite("y", y);
            return t.GroundAt(x, y);
          },
          py::arg("x"), py::arg("y"), "Bilinear ground elevation (m) at grid-frame coordinates.")
      .def("__repr__", [](const Terrain& t) {
        return "<uavrelay.Terrain " + std::to_string(t.cells()) + "x" + std::to_string(t.cells()) +
               " cells of " + std::to_string(t.cell_size_m()) + " m>";
      });

  m.def(
      "write_geotiff",
      [](const std::string& path, py::array values_in, const Terrain& terrain,
         const std::string& description) {
        Require2d(values_in, "values");
        FloatArray values = FloatArray::ensure(ToRealArray(values_in, "values"));
        if (!values) throw std::invalid_argument("values: must be numeric");
        if (values.shape(0) != terrain.rows() || values.shape(1) != terrain.cols()) {
          throw std::invalid_argument(
              "values: shape (" + std::to_string(values.shape(0)) + ", " +
              std::to_string(values.shape(1)) + ") differs from the terrain's (" +
              std::to_string(terrain.rows()) + ", " + std::to_string(terrain.cols()) + ")");
        }
        std::vector<float> v(values.data(), values.data() + values.size());
        py::gil_scoped_release release;
        WriteGeoTiff(path, v, terrain, description);
      },
      py::arg("path"), py::arg("values"), py::arg("terrain"), py::arg("description") = "",
      "Write a (rows, cols) grid on the terrain's frame as a georeferenced GeoTIFF.");
}

}  // namespace uavrelay::bindings
