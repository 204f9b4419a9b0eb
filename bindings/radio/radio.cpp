// uavrelay.RadioModel, path_loss_db, knife_edge_loss_db, channel_gain_db.
#include "uavrelay/radio/radio.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <stdexcept>

#include "bindings.hpp"
#include "convert.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/radio/knife_edge.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {

void RegisterRadio(py::module_& m) {
  py::class_<RadioModel>(m, "RadioModel", R"doc(
Channel model of eqs. 1-2: path loss, terrain diffraction, forest loss.

carrier_hz: carrier frequency (Hz); diffraction: "none", "single",
"bullington" (default) or "deygout"; earth_k: effective Earth radius factor;
forest_loss_db: extra loss for a receiver in forest below canopy_height_m.)doc")
      .def(py::init([](double carrier_hz, const std::string& diffraction, double earth_k,
                       double forest_loss_db, double canopy_height_m) {
             RadioModel r;
             r.carrier_hz = carrier_hz;
             r.diffraction = ParseDiffraction(diffraction);
             r.earth_k = earth_k;
             r.forest_loss_db = forest_loss_db;
             r.canopy_height_m = canopy_height_m;
             r.Validate();
             return r;
           }),
           py::arg("carrier_hz") = RadioModel{}.carrier_hz,
           py::arg("diffraction") = DiffractionName(RadioModel{}.diffraction),
           py::arg("earth_k") = RadioModel{}.earth_k,
           py::arg("forest_loss_db") = RadioModel{}.forest_loss_db,
           py::arg("canopy_height_m") = RadioModel{}.canopy_height_m)
      .def_property_readonly("carrier_hz", [](const RadioModel& r) { return r.carrier_hz; })
      .def_property_readonly("diffraction",
                             [](const RadioModel& r) { return DiffractionName(r.diffraction); })
      .def_property_readonly("earth_k", [](const RadioModel& r) { return r.earth_k; })
      .def_property_readonly("forest_loss_db", [](const RadioModel& r) { return r.forest_loss_db; })
      .def_property_readonly("canopy_height_m",
                             [](const RadioModel& r) { return r.canopy_height_m; })
      .def_property_readonly("wavelength_m", &RadioModel::wavelength_m)
      .def("__repr__", [](const RadioModel& r) {
        return "RadioModel(carrier_hz=" + FormatValue(r.carrier_hz) + ", diffraction='" +
               DiffractionName(r.diffraction) + "', earth_k=" + FormatValue(r.earth_k) +
               ", forest_loss_db=" + FormatValue(r.forest_loss_db) +
               ", canopy_height_m=" + FormatValue(r.canopy_height_m) + ")";
      });

  m.def(
      "diffraction_methods", [] { return DiffractionNames(); },
      "The diffraction methods: ['none', 'single', 'bullington', 'deygout'].");

  m.def(
      "path_loss_db",
      [](py::object distance_m, py::object carrier_hz, const std::string& link) {
        const Link l = ParseLink(link);
        auto f = py::vectorize([l](double d, double fc) { return PathLossDb(d, fc, l); });
        return f(ToRealArray(distance_m, "distance_m"), ToRealArray(carrier_hz, "carrier_hz"));
      },
      py::arg("distance_m"), py::arg("carrier_hz") = RadioModel{}.carrier_hz,
      py::arg("link") = LinkName(Link::kUav),
      "Path loss of eqs. 3 (link='bs') and 4 (link='uav') as a gain in dB (negative).");

  m.def(
      "knife_edge_loss_db",
      [](py::object v) {
        auto f = py::vectorize([](double x) {
          if (!std::isfinite(x)) {
            throw std::invalid_argument("v: must be finite, got " + FormatValue(x));
          }
          return KnifeEdgeLossDb(x);
        });
        return f(ToRealArray(v, "v"));
      },
      py::arg("v"), "ITU-R P.526 J(v) in dB (>= 0), vectorised over numpy arrays.");

  m.def(
      "channel_gain_db",
      [](const Terrain& terrain, const RadioModel& radio, py::object tx_xyz, py::object rx_xyz,
         const std::string& link, bool details) -> py::object {
        const Point3 tx = ToPoint(tx_xyz, "tx_xyz");
        const Point3 rx = ToPoint(rx_xyz, "rx_xyz");
        const ChannelGain g = ChannelGainDb(terrain, radio, tx, rx, ParseLink(link));
        if (!details) return py::float_(g.total_db());
        py::dict d;
        d["total_db"] = g.total_db();
        d["path_loss_db"] = g.path_loss_db;
        d["diffraction_db"] = g.diffraction_db;
        d["forest_db"] = g.forest_db;
        d["distance_m"] = g.distance_m;
        return std::move(d);
      },
      py::arg("terrain"), py::arg("radio"), py::arg("tx_xyz"), py::arg("rx_xyz"),
      py::arg("link") = "uav", py::arg("details") = false,
      "Channel gain h (dB) of eqs. 1-2 between tx and rx (grid frame, z above ground).\n"
      "details=True returns a dict with the path-loss, diffraction and forest terms.");

  m.def(
      "terrain_profile",
      [](const Terrain& terrain, const RadioModel& radio, py::object tx_xyz, py::object rx_xyz) {
        const PathProfile p =
            SampleProfile(terrain, radio, ToPoint(tx_xyz, "tx_xyz"), ToPoint(rx_xyz, "rx_xyz"));
        py::dict d;
        d["distance_m"] = p.distance_m;
        d["tx_height_m"] = p.tx_height_m;
        d["rx_height_m"] = p.rx_height_m;
        d["distances_m"] = py::array_t<double>(p.distances_m.size(), p.distances_m.data());
        d["heights_m"] = py::array_t<double>(p.heights_m.size(), p.heights_m.data());
        return d;
      },
      py::arg("terrain"), py::arg("radio"), py::arg("tx_xyz"), py::arg("rx_xyz"),
      "The sampled profile (intermediate points, heights above sea level incl. Earth bulge).");
}

}  // namespace uavrelay::bindings
