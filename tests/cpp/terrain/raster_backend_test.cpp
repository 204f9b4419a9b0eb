// Tests of the raster seam (cpp/include/uavrelay/terrain/raster_backend.hpp):
// Terrain::FromFile and WriteGeoTiff validate, then call the installed
// backend; without one they load the GDAL plug-in from beside libuavrelay.so
// (or from $UAVRELAY_RASTER_PLUGIN); a plug-in that cannot be loaded is an
// error naming the file. ctest runs each test in a process of its own, so
// each starts with no plug-in loaded; the load-failure tests skip in a
// process that has loaded it.
#include "uavrelay/terrain/raster_backend.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_messages.hpp"
#include "uavrelay/error.hpp"
#include "uavrelay/terrain/raster_writer.hpp"
#include "uavrelay/terrain/terrain.hpp"

namespace uavrelay {
namespace {

using test::MessageOf;

// Whether the message of what f throws (of type E) contains part.
template <typename E, typename F>
void ExpectThrowWithMessage(F&& f, const std::string& part) {
  const std::string message = MessageOf<E>(f);
  EXPECT_NE(message.find(part), std::string::npos) << message;
}

// Records the calls it gets; reads a flat 4 x 4 terrain.
class RecordingBackend final : public RasterBackend {
 public:
  std::string Name() const override { return "recording"; }
  Terrain ReadTerrain(const std::string& dem_path,
                      const TerrainFileOptions& options) const override {
    reads.push_back(dem_path + " cells=" + std::to_string(options.cells));
    return Terrain::FromArray(std::vector<float>(16, 5.0f), 4, 4, 10.0);
  }
  void WriteGeoTiff(const std::string& path, const std::vector<float>& values, const Terrain&,
                    const std::string& band_description) const override {
    writes.push_back(path + " " + std::to_string(values.size()) + " " + band_description);
  }
  mutable std::vector<std::string> reads, writes;
};

class RasterBackendTest : public ::testing::Test {
 protected:
  void TearDown() override { SetRasterBackend(nullptr); }
};

TEST_F(RasterBackendTest, InstalledBackendGetsValidatedCalls) {
  auto backend = std::make_shared<RecordingBackend>();
  SetRasterBackend(backend);
  EXPECT_EQ(ActiveRasterBackend().get(), backend.get());
  TerrainFileOptions options;
  options.cells = 4;
  const Terrain t = Terrain::FromFile("dem.tif", options);
  EXPECT_EQ(t.cells(), 4);
  EXPECT_FLOAT_EQ(t.ElevationAt(3, 3), 5.0f);
  WriteGeoTiff("out.tif", std::vector<float>(16, 1.0f), t, "power");
  EXPECT_EQ(backend->reads, std::vector<std::string>{"dem.tif cells=4"});
  EXPECT_EQ(backend->writes, std::vector<std::string>{"out.tif 16 power"});
  EXPECT_FALSE(RasterPluginLoaded());
}

TEST_F(RasterBackendTest, InvalidArgumentsNeverReachTheBackend) {
  auto backend = std::make_shared<RecordingBackend>();
  SetRasterBackend(backend);
  TerrainFileOptions options;
  options.cells = 1;
  ExpectThrowWithMessage<std::invalid_argument>([&] { Terrain::FromFile("dem.tif", options); },
                                                "cells: must be >= 2, got 1");
  ExpectThrowWithMessage<std::invalid_argument>([&] { Terrain::FromFile("", {}); },
                                                "dem_path: must not be empty");
  const Terrain t = Terrain::FromArray(std::vector<float>(16, 0.0f), 4, 4, 10.0);
  ExpectThrowWithMessage<std::invalid_argument>(
      [&] { WriteGeoTiff("out.tif", std::vector<float>(3, 1.0f), t, ""); },
      "values: expected 16 values (a 4 x 4 grid), got 3");
  EXPECT_TRUE(backend->reads.empty());
  EXPECT_TRUE(backend->writes.empty());
}

TEST_F(RasterBackendTest, DefaultIsTheGdalPluginBesideTheLibrary) {
  unsetenv("UAVRELAY_RASTER_PLUGIN");
  const std::string path = RasterPluginPath();
  EXPECT_NE(path.find(std::string("/") + kGdalPluginFile), std::string::npos) << path;
  EXPECT_EQ(ActiveRasterBackend()->Name(), "gdal");
  EXPECT_TRUE(RasterPluginLoaded());
  // The plug-in's exceptions are the core's types.
  ExpectThrowWithMessage<Error>([] { Terrain::FromFile("/nonexistent/dem.tif"); },
                                "dem_path: cannot open '/nonexistent/dem.tif' as a raster");
}

TEST_F(RasterBackendTest, UnloadablePluginIsAnErrorNamingTheFile) {
  if (RasterPluginLoaded())
    GTEST_SKIP() << "the plug-in is loaded already (run alone, as ctest does)";
  setenv("UAVRELAY_RASTER_PLUGIN", "/nonexistent/libplugin.so", /*overwrite=*/1);
  EXPECT_EQ(RasterPluginPath(), "/nonexistent/libplugin.so");
  ExpectThrowWithMessage<Error>([] { Terrain::FromFile("dem.tif"); },
                                "raster files need the plug-in /nonexistent/libplugin.so: ");
  EXPECT_FALSE(RasterPluginLoaded());
  // An installed backend still works, and nullptr goes back to the plug-in.
  SetRasterBackend(std::make_shared<RecordingBackend>());
  EXPECT_EQ(ActiveRasterBackend()->Name(), "recording");
  SetRasterBackend(nullptr);
  EXPECT_THROW(ActiveRasterBackend(), Error);
  unsetenv("UAVRELAY_RASTER_PLUGIN");
}

TEST_F(RasterBackendTest, LibraryWithoutTheEntryPointIsNotAPlugin) {
  if (RasterPluginLoaded())
    GTEST_SKIP() << "the plug-in is loaded already (run alone, as ctest does)";
  // libuavrelay.so itself loads but exports no uavrelay_create_raster_backend.
  const std::string plugin = RasterPluginPath();
  const std::string core = plugin.substr(0, plugin.rfind('/')) + "/libuavrelay.so";
  setenv("UAVRELAY_RASTER_PLUGIN", core.c_str(), /*overwrite=*/1);
  ExpectThrowWithMessage<Error>(
      [] { ActiveRasterBackend(); },
      core + ": is not a raster plug-in (no symbol " + kRasterPluginEntry + ")");
  unsetenv("UAVRELAY_RASTER_PLUGIN");
}

}  // namespace
}  // namespace uavrelay
