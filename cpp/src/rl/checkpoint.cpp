// The checkpoint file of a training run (checkpoint.hpp).
#include "uavrelay/rl/checkpoint.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include "uavrelay/error.hpp"
#include "uavrelay/io/byte_stream.hpp"
#include "uavrelay/io/file.hpp"

namespace uavrelay::rl {

namespace {

constexpr char kMagic[8] = {'U', 'A', 'V', 'R', 'C', 'K', 'P', 'T'};
constexpr std::uint32_t kFormatVersion = 1;

// The record fields in file order (EpisodeCsvColumns order).
template <typename F, typename R>
void ForEachRecordField(F&& f, R& r) {
  f(r.episode);
  f(r.steps);
  f(r.episode_return);
  f(r.mean_reward);
  f(r.r1);
  f(r.r2);
  f(r.r3);
  f(r.penalty);
  f(r.min_user_power_dbm);
  f(r.mean_user_power_dbm);
  f(r.coverage);
  f(r.critic_loss);
  f(r.actor_loss);
  f(r.updates);
  f(r.total_steps);
  f(r.exploration_sigma);
  f(r.wall_time_s);
  f(r.eval_return);
  f(r.eval_min_user_power_dbm);
}

// The trailing part written when channels, ratio or environments differ
// from their defaults (checkpoint.hpp).
void ReadExtension(ByteReader& in, Checkpoint* c) {
  const std::int64_t channels = in.I64("shape.map_channels");
  if (channels < 1 || channels > c->shape.map_rows || c->shape.map_rows % channels != 0) {
    in.Fail("shape.map_channels: must divide shape.map_rows (" + std::to_string(c->shape.map_rows) +
            "), got " + std::to_string(channels));
  }
  c->shape.map_channels = static_cast<int>(channels);
  c->update_transitions = in.I64("update_transitions");
  if (c->update_transitions < 0) in.Fail("update_transitions: negative");
  const std::int64_t n = in.I64("extra_env_states.size");
  // Each state is at least its 4-byte length.
  if (n < 0 || static_cast<std::uint64_t>(n) > in.remaining() / 4) {
    in.Fail("extra_env_states: bad count " + std::to_string(n));
  }
  for (std::int64_t i = 0; i < n; ++i) c->extra_env_states.push_back(in.Str("extra_env_states"));
  c->init_from = in.Str("init_from");
}

}  // namespace

std::string WriteCheckpointBytes(const Checkpoint& c) {
  ByteWriter out(kMagic, kFormatVersion);
  out.Str(c.library_version);
  out.Str(c.algorithm);
  out.I64(static_cast<std::int64_t>(c.seed));
  out.Str(c.config_yaml);
  out.I64(c.shape.map_rows);
  out.I64(c.shape.map_cols);
  out.I64(c.shape.vector_size);
  out.I64(c.shape.action_size);
  out.I64(c.episodes_done);
  out.I64(c.total_steps);
  out.F64(c.wall_time_s);
  out.Str(c.agent_state);
  out.Str(c.replay_state);
  out.Str(c.env_state);
  out.Str(c.action_rng);
  out.Str(c.replay_rng);
  out.I64(static_cast<std::int64_t>(c.history.size()));
  for (const EpisodeRecord& r : c.history) {
    ForEachRecordField(
        [&](const auto& v) {
          if constexpr (std::is_floating_point_v<std::decay_t<decltype(v)>>) {
            out.F64(v);
          } else {
            out.I64(static_cast<std::int64_t>(v));
          }
        },
        r);
  }
  if (c.shape.map_channels != 1 || c.update_transitions != 0 || !c.extra_env_states.empty() ||
      !c.init_from.empty()) {
    out.I64(c.shape.map_channels);
    out.I64(c.update_transitions);
    out.I64(static_cast<std::int64_t>(c.extra_env_states.size()));
    for (const std::string& state : c.extra_env_states) out.Str(state);
    out.Str(c.init_from);
  }
  return out.Finish();
}

Checkpoint ReadCheckpointBytes(const std::string& bytes, const std::string& source) {
  ByteReader in(bytes, kMagic, kFormatVersion, source);
  Checkpoint c;
  c.library_version = in.Str("library_version");
  c.algorithm = in.Str("algorithm");
  c.seed = static_cast<std::uint64_t>(in.I64("seed"));
  c.config_yaml = in.Str("config");
  auto dim = [&](const char* field, std::int64_t lo) {
    const std::int64_t v = in.I64(field);
    if (v < lo || v > (1 << 24)) {
      in.Fail(std::string(field) + ": out of range, got " + std::to_string(v));
    }
    return static_cast<int>(v);
  };
  c.shape.map_rows = dim("shape.map_rows", 1);
  c.shape.map_cols = dim("shape.map_cols", 1);
  c.shape.vector_size = dim("shape.vector_size", 0);
  c.shape.action_size = dim("shape.action_size", 1);
  c.episodes_done = in.I64("episodes_done");
  c.total_steps = in.I64("total_steps");
  c.wall_time_s = in.F64("wall_time_s");
  if (c.episodes_done < 0 || c.total_steps < 0) in.Fail("negative counters");
  c.agent_state = in.Str("agent");
  c.replay_state = in.Str("replay");
  c.env_state = in.Str("environment");
  c.action_rng = in.Str("action_rng");
  c.replay_rng = in.Str("replay_rng");
  const std::int64_t n = in.I64("history.size");
  if (n != c.episodes_done) {
    in.Fail("history holds " + std::to_string(n) + " episodes, expected " +
            std::to_string(c.episodes_done));
  }
  // 19 eight-byte fields per episode must be in the file before allocating.
  constexpr std::size_t kRecordBytes = 19 * 8;
  if (static_cast<std::uint64_t>(n) > in.remaining() / kRecordBytes) {
    in.Fail("truncated: history of " + std::to_string(n) + " episodes, " +
            std::to_string(in.remaining()) + " bytes left");
  }
  c.history.resize(static_cast<std::size_t>(n));
  for (EpisodeRecord& r : c.history) {
    ForEachRecordField(
        [&](auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_floating_point_v<T>) {
            v = in.F64("history");
          } else {
            const std::int64_t x = in.I64("history");
            // EpisodeRecord::steps is an int: reject, do not wrap.
            if (x < std::numeric_limits<T>::min() || x > std::numeric_limits<T>::max()) {
              in.Fail("history: integer field out of range, got " + std::to_string(x));
            }
            v = static_cast<T>(x);
          }
        },
        r);
  }
  if (in.remaining() > 0) ReadExtension(in, &c);
  in.ExpectEnd();
  return c;
}

void SaveCheckpointFile(const Checkpoint& checkpoint, const std::string& path) {
  WriteFileAtomically(path, WriteCheckpointBytes(checkpoint));
}

Checkpoint LoadCheckpointFile(const std::string& path) {
  return ReadCheckpointBytes(ReadFileBytes(path), path);
}

std::string ResolveCheckpointPath(const std::string& run_folder_or_checkpoint) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(run_folder_or_checkpoint, ec)) {
    const fs::path p = fs::path(run_folder_or_checkpoint) / kCheckpointFile;
    if (!fs::exists(p, ec)) {
      throw Error(run_folder_or_checkpoint + ": no " + kCheckpointFile +
                  " in this folder (is it a training run folder?)");
    }
    return p.string();
  }
  if (!fs::exists(run_folder_or_checkpoint, ec)) {
    throw Error(run_folder_or_checkpoint + ": no such run folder or checkpoint file");
  }
  return run_folder_or_checkpoint;
}

}  // namespace uavrelay::rl
