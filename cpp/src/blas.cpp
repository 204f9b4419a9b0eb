#include "uavrelay/blas.hpp"

#include <cblas.h>

namespace uavrelay {

std::string BlasCore() {
  const char* name = openblas_get_corename();
  return name == nullptr ? "" : name;
}

}  // namespace uavrelay
