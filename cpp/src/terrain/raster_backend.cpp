// The process's raster backend (raster_backend.hpp): an installed one, or
// the GDAL plug-in loaded with dlopen on first use.
#include "uavrelay/terrain/raster_backend.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "uavrelay/error.hpp"

namespace uavrelay {
namespace {

struct BackendState {
  std::mutex mutex;
  std::shared_ptr<const RasterBackend> installed;
  std::shared_ptr<const RasterBackend> plugin;  // once loaded, for the process
};

BackendState& State() {
  static BackendState* state = new BackendState();  // never destroyed: used at exit
  return *state;
}

// The folder of the shared object holding this function (libuavrelay.so).
std::string LibraryFolder() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&LibraryFolder), &info) == 0 || info.dli_fname == nullptr) {
    throw Error("raster files: cannot locate the uavrelay library file (dladdr failed)");
  }
  const std::string self = info.dli_fname;
  const std::size_t slash = self.rfind('/');
  return slash == std::string::npos ? "." : self.substr(0, slash);
}

// Loads the plug-in; RTLD_LOCAL keeps its symbols (and GDAL's) to itself,
// RTLD_NODELETE keeps it mapped for the backend's lifetime.
std::shared_ptr<const RasterBackend> LoadPlugin() {
  const std::string path = RasterPluginPath();
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
  if (handle == nullptr) {
    const char* why = dlerror();
    throw Error("raster files need the plug-in " + path + ": " +
                (why != nullptr ? why : "dlopen failed"));
  }
  auto entry = reinterpret_cast<RasterPluginEntry>(dlsym(handle, kRasterPluginEntry));
  if (entry == nullptr) {
    throw Error(path + ": is not a raster plug-in (no symbol " + kRasterPluginEntry + ")");
  }
  RasterBackend* backend = entry();
  if (backend == nullptr) throw Error(path + ": " + kRasterPluginEntry + " returned no backend");
  // The plug-in owns the backend for the process: never deleted.
  return std::shared_ptr<const RasterBackend>(backend, [](const RasterBackend*) {});
}

}  // namespace

void SetRasterBackend(std::shared_ptr<const RasterBackend> backend) {
  BackendState& s = State();
  const std::lock_guard<std::mutex> lock(s.mutex);
  s.installed = std::move(backend);
}

std::shared_ptr<const RasterBackend> ActiveRasterBackend() {
  BackendState& s = State();
  const std::lock_guard<std::mutex> lock(s.mutex);
  if (s.installed) return s.installed;
  if (!s.plugin) s.plugin = LoadPlugin();
  return s.plugin;
}

std::string RasterPluginPath() {
  const char* env = std::getenv("UAVRELAY_RASTER_PLUGIN");
  if (env != nullptr && env[0] != '\0') return env;
  return LibraryFolder() + "/" + kGdalPluginFile;
}

bool RasterPluginLoaded() {
  BackendState& s = State();
  const std::lock_guard<std::mutex> lock(s.mutex);
  return s.plugin != nullptr;
}

}  // namespace uavrelay
