// Writes the seed corpora of the harnesses with the library's own writers:
//   make_fuzz_corpus <tests/fuzz/corpus>
// (make fuzz runs it before fuzzing; the files are small and committed).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "fuzz_common.hpp"
#include "uavrelay/config/config.hpp"
#include "uavrelay/io/byte_stream.hpp"
#include "uavrelay/io/file.hpp"
#include "uavrelay/pca/map_compressor.hpp"
#include "uavrelay/pca/pca.hpp"
#include "uavrelay/rl/checkpoint.hpp"
#include "uavrelay/terrain/raster_writer.hpp"
#include "uavrelay/terrain/terrain.hpp"

#ifdef UAVRELAY_FUZZ_RL
#include "fuzz_agent.hpp"
#include "rl/random_batch.hpp"  // tests/cpp
#endif

#include <cpl_conv.h>
#include <gdal.h>
#include <ogr_srs_api.h>

namespace fs = std::filesystem;
using uavrelay::RowMatrixXd;
using uavrelay::RowMatrixXf;

namespace {

void Put(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream out(dir / name, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string Slurp(const std::string& path) { return uavrelay::ReadFileBytes(path); }

RowMatrixXd Random(int rows, int cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n;
  RowMatrixXd x(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) x(i, j) = n(rng) * (1 + j % 3);
  return x;
}

// config: the resolved default configuration, and a small hand-written one.
void WriteConfigCorpus(const fs::path& root) {
  Put(root / "fuzz_config", "default.yaml", uavrelay::ConfigToYaml(uavrelay::DefaultConfig()));
  Put(root / "fuzz_config", "small.yaml",
      "seed: 3\nenv:\n  grid:\n    cells: 16\n  pca:\n    n_components: 4\n"
      "agent:\n  td3:\n    actor_lr: 5.0e-4\n");
}

// PCA state: selector byte (0 PCA, 1 MapCompressor, 2 compressor state) +
// file without checksum. `tmp` is a scratch file.
void WritePcaCorpus(const fs::path& root, const std::string& tmp) {
  uavrelay::PcaOptions o;
  o.n_components = 3;
  uavrelay::IncrementalPCA pca(o);
  pca.Fit(Random(12, 6, 1));
  pca.Save(tmp);
  Put(root / "fuzz_pca_state", "pca_n3.bin",
      std::string(1, '\0') + uavrelay::fuzz::WithoutChecksum(Slurp(tmp)));
  uavrelay::PcaOptions v;
  v.variance = 0.9;
  uavrelay::IncrementalPCA pv(v);
  pv.Fit(Random(10, 5, 2));
  pv.Save(tmp);
  Put(root / "fuzz_pca_state", "pca_variance.bin",
      std::string(1, '\0') + uavrelay::fuzz::WithoutChecksum(Slurp(tmp)));
}

// MapCompressor files and states (selectors 1 and 2), rows and maps modes.
void WriteCompressorCorpus(const fs::path& root, const std::string& tmp) {
  for (int mode = 0; mode < 2; ++mode) {
    uavrelay::MapCompressorOptions o;
    o.mode = mode ? uavrelay::CompressionMode::kMaps : uavrelay::CompressionMode::kRows;
    o.pca = uavrelay::PcaOptions{};
    o.pca.n_components = 2;
    uavrelay::MapCompressor c(4, o);
    std::vector<RowMatrixXf> maps;
    for (int i = 0; i < 4; ++i) maps.push_back(Random(4, 4, 10 + i).cast<float>());
    c.FitBatch(maps);
    c.Save(tmp);
    Put(root / "fuzz_pca_state", mode ? "compressor_maps.bin" : "compressor_rows.bin",
        std::string(1, '\1') + uavrelay::fuzz::WithoutChecksum(Slurp(tmp)));
    // The state with two pending maps (fit_batch_maps 4).
    uavrelay::MapCompressorOptions po = o;
    po.fit_batch_maps = 4;
    uavrelay::MapCompressor pc(4, po);
    pc.FitBatch(maps);
    pc.Observe(maps[0]);
    pc.Observe(maps[1]);
    uavrelay::ByteWriter w(uavrelay::fuzz::kCompressorStateMagic, 1);
    pc.WriteState(w);
    Put(root / "fuzz_pca_state", mode ? "state_maps.bin" : "state_rows.bin",
        std::string(1, '\2') + uavrelay::fuzz::WithoutChecksum(w.Finish()));
  }
}

// Checkpoint container: small blobs, two history records, and none.
void WriteCheckpointCorpus(const fs::path& root) {
  uavrelay::rl::Checkpoint c;
  c.library_version = "0.1.0";
  c.algorithm = "etd3";
  c.seed = 7;
  c.config_yaml = "seed: 7\n";
  c.shape.map_rows = 4;
  c.shape.map_cols = 4;
  c.shape.vector_size = 6;
  c.shape.action_size = 2;
  c.episodes_done = 2;
  c.total_steps = 20;
  c.wall_time_s = 1.5;
  c.agent_state = "agent";
  c.replay_state = "replay";
  c.env_state = "env";
  c.action_rng = "1 2 3";
  c.replay_rng = "4 5 6";
  c.history.resize(2);
  c.history[0].episode = 1;
  c.history[1].episode = 2;
  Put(root / "fuzz_checkpoint", "two_episodes.bin",
      uavrelay::fuzz::WithoutChecksum(uavrelay::rl::WriteCheckpointBytes(c)));
  c.episodes_done = 0;
  c.history.clear();
  Put(root / "fuzz_checkpoint", "empty_history.bin",
      uavrelay::fuzz::WithoutChecksum(uavrelay::rl::WriteCheckpointBytes(c)));
}

#ifdef UAVRELAY_FUZZ_RL
// Agent state (fuzz_agent.hpp's agent): fresh, and after updates and
// episodes (Adam moments, counters and the noise RNG away from zero).
void WriteAgentCorpus(const fs::path& root) {
  using uavrelay::fuzz::kFuzzAgentShape;
  uavrelay::rl::Td3Agent agent(uavrelay::fuzz::FuzzAgentOptions(), kFuzzAgentShape);
  std::string bytes;
  agent.Save(&bytes);
  Put(root / "fuzz_agent_state", "fresh.bin", uavrelay::fuzz::WithoutChecksum(bytes));
  const uavrelay::rl::Batch batch = uavrelay::rl::RandomBatch(4, kFuzzAgentShape, 5);
  for (int i = 0; i < 5; ++i) agent.Update(batch.view());
  agent.EndEpisode();
  agent.EndEpisode();
  agent.Save(&bytes);
  Put(root / "fuzz_agent_state", "updated.bin", uavrelay::fuzz::WithoutChecksum(bytes));
}
#endif

// Two small GeoTIFFs in UTM zone 32N written by the library (8 and 20 cells).
void WriteUtmRasters(const fs::path& root, const std::string& tmp, const char* wkt) {
  uavrelay::GeoReference geo;
  geo.known = true;
  geo.crs_wkt = wkt;
  geo.origin_x = 400000.0;
  geo.origin_y = 5100000.0;
  for (int cells : {8, 20}) {
    std::vector<float> z(static_cast<std::size_t>(cells) * cells);
    for (std::size_t i = 0; i < z.size(); ++i) z[i] = 500.0f + 3.0f * (i % 17);
    uavrelay::Terrain t = uavrelay::Terrain::FromArray(z, cells, cells, 2000.0 / cells);
    t.set_georeference(geo);
    const std::string tif = tmp + ".tif";
    uavrelay::WriteGeoTiff(tif, z, t, "elevation");
    Put(root / "fuzz_terrain_file", "utm_" + std::to_string(cells) + ".bin",
        std::string(1, cells == 8 ? '\0' : '\4') + Slurp(tif));
    std::remove(tif.c_str());
  }
}

// An Int16 GeoTIFF with a nodata value and a few nodata cells, written
// through GDAL directly. False when GDAL fails to write the band.
bool WriteInt16NodataRaster(const fs::path& root, const std::string& tmp, const char* wkt) {
  GDALAllRegister();
  const std::string tif = tmp + ".tif";
  GDALDatasetH ds =
      GDALCreate(GDALGetDriverByName("GTiff"), tif.c_str(), 10, 10, 1, GDT_Int16, nullptr);
  double gt[6] = {400000.0, 200.0, 0.0, 5100000.0, 0.0, -200.0};
  GDALSetGeoTransform(ds, gt);
  GDALSetProjection(ds, wkt);
  GDALRasterBandH band = GDALGetRasterBand(ds, 1);
  GDALSetRasterNoDataValue(band, -32768);
  std::int16_t v[100];
  for (int i = 0; i < 100; ++i) v[i] = (i % 7 == 0) ? -32768 : static_cast<std::int16_t>(800 + i);
  if (GDALRasterIO(band, GF_Write, 0, 0, 10, 10, v, 10, 10, GDT_Int16, 0, 0) != CE_None) {
    return false;
  }
  GDALClose(ds);
  Put(root / "fuzz_terrain_file", "int16_nodata.bin", std::string(1, '\0') + Slurp(tif));
  std::remove(tif.c_str());
  return true;
}

// Rasters: selector byte (bit 0-1: file name, bit 2: 200 m window; see
// fuzz_terrain_file.cpp) + a small GeoTIFF in UTM zone 32N. False when
// GDAL fails to write one.
bool WriteTerrainCorpus(const fs::path& root, const std::string& tmp) {
  OGRSpatialReferenceH srs = OSRNewSpatialReference(nullptr);
  OSRImportFromEPSG(srs, 32632);
  char* wkt = nullptr;
  OSRExportToWkt(srs, &wkt);
  WriteUtmRasters(root, tmp, wkt);
  const bool ok = WriteInt16NodataRaster(root, tmp, wkt);
  CPLFree(wkt);
  OSRDestroySpatialReference(srs);
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_fuzz_corpus CORPUS_DIR\n");
    return 2;
  }
  const fs::path root = argv[1];
  const std::string tmp = (fs::temp_directory_path() / "uavrelay_corpus.tmp").string();
  WriteConfigCorpus(root);
  WritePcaCorpus(root, tmp);
  WriteCompressorCorpus(root, tmp);
  WriteCheckpointCorpus(root);
#ifdef UAVRELAY_FUZZ_RL
  WriteAgentCorpus(root);
#endif
  if (!WriteTerrainCorpus(root, tmp)) return 1;
  std::remove(tmp.c_str());
  return 0;
}
