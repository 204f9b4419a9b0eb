// libFuzzer harness: Terrain::FromFile on a raster held in memory (GDAL's
// /vsimem/), so every driver GDAL registers sees the bytes: GeoTIFF, .hgt,
// ASCII grids, ... The window is small (16 x 16 cells) to keep iterations
// fast. Documented failures: uavrelay::Error (unreadable, no CRS, window
// outside, no valid data) and std::invalid_argument.
#include <cpl_conv.h>
#include <cpl_vsi.h>

#include <cstdint>
#include <stdexcept>
#include <string>

#include "uavrelay/error.hpp"
#include "uavrelay/terrain/terrain.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  CPLSetConfigOption("CPL_LOG", "/dev/null");    // quiet GDAL warnings
  CPLSetConfigOption("GDAL_PAM_ENABLED", "NO");  // no .aux.xml side files
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The first byte picks the options (file name suffix, which some drivers
  // key on, and whether the centre is given); the rest is the file.
  if (size < 1) return 0;
  static const char* kNames[] = {"/vsimem/fuzz.tif", "/vsimem/N46E007.hgt", "/vsimem/fuzz.asc",
                                 "/vsimem/fuzz.dem"};
  const std::string path = kNames[data[0] & 3];
  VSILFILE* f = VSIFileFromMemBuffer(path.c_str(), const_cast<GByte*>(data + 1),
                                     static_cast<vsi_l_offset>(size - 1), FALSE);
  if (f == nullptr) return 0;
  VSIFCloseL(f);
  uavrelay::TerrainFileOptions options;
  options.cells = 16;
  options.size_m = (data[0] & 4) ? 200.0 : 2000.0;
  try {
    const uavrelay::Terrain t = uavrelay::Terrain::FromFile(path, options);
    volatile double g = t.GroundAt(t.size_m() / 2, t.size_m() / 2);
    (void)g;
  } catch (const uavrelay::Error&) {
  } catch (const std::invalid_argument&) {
  }
  VSIUnlink(path.c_str());
  return 0;
}
