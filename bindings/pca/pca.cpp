// uavrelay.IncrementalPCA: scikit-learn's API over the C++ implementation.
#include "uavrelay/pca/pca.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <optional>
#include <stdexcept>

#include "bindings.hpp"
#include "convert.hpp"
#include "int_arg.hpp"
#include "uavrelay/error.hpp"

namespace py = pybind11;

namespace uavrelay::bindings {
namespace {

// IncrementalPCA plus scikit-learn's batch_size constructor argument.
struct PyIncrementalPCA {
  IncrementalPCA pca;
  std::optional<int> batch_size;
};

const IncrementalPCA& Fitted(const PyIncrementalPCA& self, const char* attribute) {
  if (!self.pca.fitted()) {
    throw py::attribute_error(std::string("IncrementalPCA.") + attribute +
                              ": not fitted yet; call partial_fit or fit first");
  }
  return self.pca;
}

void PartialFit(PyIncrementalPCA& self, py::handle x_in) {
  auto x = To2dDouble(x_in, "X");
  py::gil_scoped_release release;
  self.pca.PartialFit(AsRowMap(x));
}

void Fit(PyIncrementalPCA& self, py::handle x_in, const std::optional<IntArg>& batch_size_arg) {
  const std::optional<int> batch_size = OptionalAs<int>(batch_size_arg, "batch_size");
  auto x = To2dDouble(x_in, "X");
  const int size = batch_size.value_or(self.batch_size.value_or(0));
  if (batch_size && *batch_size < 1) {
    throw std::invalid_argument("batch_size: must be >= 1, got " + std::to_string(*batch_size));
  }
  // fit() starts afresh, as in scikit-learn.
  IncrementalPCA fresh(self.pca.options());
  {
    py::gil_scoped_release release;
    fresh.Fit(AsRowMap(x), size);
  }
  self.pca = std::move(fresh);
}

py::array Transform(const PyIncrementalPCA& self, py::handle x_in) {
  auto x = To2dDouble(x_in, "X");
  if (!self.pca.fitted()) {
    throw NotFittedError("IncrementalPCA.transform: not fitted yet; call partial_fit or fit first");
  }
  RowMatrixXd z;
  {
    py::gil_scoped_release release;
    z = self.pca.Transform(AsRowMap(x));
  }
  return ToNumpy(z);
}

}  // namespace

void RegisterPca(py::module_& m) {
  py::class_<PyIncrementalPCA>(m, "IncrementalPCA", R"doc(
Incremental PCA (Ross et al. 2008), scikit-learn's algorithm and API.

Select the kept components with at most one of: n_components (a count),
fraction (ceil(fraction * n_features) components, the paper's 22%), or
variance (the fewest components whose explained-variance ratio of the total
variance reaches the target, the paper's 99.5%; re-selected after each
partial fit until freeze()). batch_size is fit()'s default batch
(5 * n_features when None).)doc")
      .def(
          py::init([](const std::optional<IntArg>& n_components, std::optional<double> variance,
                      std::optional<double> fraction, const std::optional<IntArg>& batch_size_arg) {
            const std::optional<int> batch_size = OptionalAs<int>(batch_size_arg, "batch_size");
            PcaOptions o;
            o.n_components = OptionalAs<int>(n_components, "n_components");
            o.variance = variance;
            o.fraction = fraction;
            if (batch_size && *batch_size < 1) {
              throw std::invalid_argument("batch_size: must be >= 1, got " +
                                          std::to_string(*batch_size));
            }
            return PyIncrementalPCA{IncrementalPCA(o), batch_size};
          }),
          py::arg("n_components") = py::none(), py::arg("variance") = py::none(),
          py::arg("fraction") = py::none(), py::arg("batch_size") = py::none())
      .def(
          "partial_fit",
          [](py::object self, py::handle x) {
            PartialFit(self.cast<PyIncrementalPCA&>(), x);
            return self;
          },
          py::arg("X"), "Update the basis with one batch (rows are samples); returns self.")
      .def(
          "fit",
          [](py::object self, py::handle x, const std::optional<IntArg>& batch_size) {
            Fit(self.cast<PyIncrementalPCA&>(), x, batch_size);
            return self;
          },
          py::arg("X"), py::arg("batch_size") = py::none(),
          "Fit from scratch in batches of batch_size rows; returns self.")
      .def("transform", &Transform, py::arg("X"), "Scores (X - mean_) @ components_.T.")
      .def(
          "fit_transform",
          [](PyIncrementalPCA& self, py::handle x, const std::optional<IntArg>& batch_size) {
            Fit(self, x, batch_size);
            return Transform(self, x);
          },
          py::arg("X"), py::arg("batch_size") = py::none())
      .def(
          "inverse_transform",
          [](const PyIncrementalPCA& self, py::handle z_in) {
            auto z = To2dDouble(z_in, "X");
            if (!self.pca.fitted()) {
              throw NotFittedError(
                  "IncrementalPCA.inverse_transform: not fitted yet; call partial_fit or fit "
                  "first");
            }
            return ToNumpy(self.pca.InverseTransform(AsRowMap(z)));
          },
          py::arg("X"), "Reconstruction X @ components_ + mean_.")
      .def(
          "freeze", [](PyIncrementalPCA& self) { self.pca.Freeze(); },
          "Fix n_components_ at its current value (the basis keeps updating).")
      .def_property_readonly("frozen", [](const PyIncrementalPCA& s) { return s.pca.frozen(); })
      .def_property_readonly("n_components",
                             [](const PyIncrementalPCA& s) { return s.pca.options().n_components; })
      .def_property_readonly("variance",
                             [](const PyIncrementalPCA& s) { return s.pca.options().variance; })
      .def_property_readonly("fraction",
                             [](const PyIncrementalPCA& s) { return s.pca.options().fraction; })
      .def_property_readonly("batch_size", [](const PyIncrementalPCA& s) { return s.batch_size; })
      .def_property_readonly(
          "components_",
          [](const PyIncrementalPCA& s) { return ToNumpy(Fitted(s, "components_").components()); })
      .def_property_readonly(
          "mean_",
          [](const PyIncrementalPCA& s) { return VectorToNumpy(Fitted(s, "mean_").mean()); })
      .def_property_readonly(
          "var_", [](const PyIncrementalPCA& s) { return VectorToNumpy(Fitted(s, "var_").var()); })
      .def_property_readonly(
          "explained_variance_",
          [](const PyIncrementalPCA& s) {
            return VectorToNumpy(Fitted(s, "explained_variance_").explained_variance());
          })
      .def_property_readonly(
          "explained_variance_ratio_",
          [](const PyIncrementalPCA& s) {
            return VectorToNumpy(Fitted(s, "explained_variance_ratio_").explained_variance_ratio());
          })
      .def_property_readonly(
          "singular_values_",
          [](const PyIncrementalPCA& s) {
            return VectorToNumpy(Fitted(s, "singular_values_").singular_values());
          })
      .def_property_readonly(
          "noise_variance_",
          [](const PyIncrementalPCA& s) { return Fitted(s, "noise_variance_").noise_variance(); })
      .def_property_readonly(
          "n_components_",
          [](const PyIncrementalPCA& s) { return Fitted(s, "n_components_").n_components(); })
      .def_property_readonly(
          "n_features_in_",
          [](const PyIncrementalPCA& s) { return Fitted(s, "n_features_in_").n_features(); })
      .def_property_readonly(
          "n_samples_seen_",
          [](const PyIncrementalPCA& s) { return Fitted(s, "n_samples_seen_").n_samples_seen(); })
      .def_property_readonly(
          "all_explained_variance_ratio_",
          [](const PyIncrementalPCA& s) {
            return VectorToNumpy(
                Fitted(s, "all_explained_variance_ratio_").all_explained_variance_ratio());
          },
          "Explained-variance ratios of every singular value of the last update.")
      .def(
          "save", [](const PyIncrementalPCA& s, const std::string& path) { s.pca.Save(path); },
          py::arg("path"), "Write the fitted state to a small versioned file (atomically).")
      .def_static(
          "load",
          [](const std::string& path) {
            return PyIncrementalPCA{IncrementalPCA::Load(path), {}};
          },
          py::arg("path"), "Read a state written by save(); uavrelay.Error for bad files.")
      .def("__repr__", [](const PyIncrementalPCA& s) {
        const PcaOptions& o = s.pca.options();
        std::string sel = o.n_components ? "n_components=" + std::to_string(*o.n_components)
                          : o.fraction   ? "fraction=" + std::to_string(*o.fraction)
                          : o.variance   ? "variance=" + std::to_string(*o.variance)
                                         : "";
        return "IncrementalPCA(" + sel + ")";
      });
}

py::object PcaToPython(const IncrementalPCA& pca) {
  return py::cast(PyIncrementalPCA{pca, std::nullopt});
}

}  // namespace uavrelay::bindings
