// Registration functions of the pybind11 module uavrelay._core, one per C++
// module (bindings/<module>.cpp mirrors cpp/include/uavrelay/<module>.hpp).
#pragma once

#include <pybind11/pybind11.h>

namespace uavrelay::bindings {

void RegisterError(pybind11::module_& m);
void RegisterTerrain(pybind11::module_& m);
void RegisterRadio(pybind11::module_& m);
void RegisterCoverage(pybind11::module_& m);
void RegisterPca(pybind11::module_& m);

}  // namespace uavrelay::bindings
