// ReplayMemory::Save / Load (replay/replay.hpp): the section layout, in the
// ByteWriter fields of io/byte_stream.hpp:
//   Str "uavrelay.rl.ReplayMemory", U32 format version (1), U32 kind
//   (0 uniform, 1 prioritized), I64 capacity, map_rows, frame_cols,
//   stack_depth, vector_size, action_size, I64 steps written, then the
//   slots in use [0, min(written, capacity)): F32 frames, vectors, actions,
//   rewards, U8 terminal and start flags. The prioritized memory appends its
//   fields (prioritized_replay.cpp).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "uavrelay/io/byte_stream.hpp"
#include "uavrelay/replay/replay.hpp"

namespace uavrelay {
namespace {

constexpr std::int64_t kMaxFloatsPerSlot = std::int64_t{1} << 24;
const char kSection[] = "uavrelay.rl.ReplayMemory";
constexpr std::uint32_t kFormatVersion = 1;

}  // namespace

void ReplayMemory::Save(ByteWriter& out) const { SaveStorage(out, kUniformKind); }

void ReplayMemory::SaveStorage(ByteWriter& out, std::uint32_t kind) const {
  const ReplayOptions& o = options_;
  out.Str(kSection);
  out.U32(kFormatVersion);
  out.U32(kind);
  out.I64(o.capacity);
  out.I64(o.map_rows);
  out.I64(o.frame_cols);
  out.I64(o.stack_depth);
  out.I64(o.vector_size);
  out.I64(o.action_size);
  out.I64(written_);
  // Slots [0, held_) are the ones in use (the ring fills from slot 0).
  const std::size_t n = static_cast<std::size_t>(held_);
  out.F32Array(frames_.data(), n * o.frame_size());
  out.F32Array(vectors_.data(), n * o.vector_size);
  out.F32Array(actions_.data(), n * o.action_size);
  out.F32Array(rewards_.data(), n);
  out.U8Array(terminal_.data(), n);
  out.U8Array(start_.data(), n);
}

std::uint32_t ReplayMemory::ReadKind(ByteReader& in) {
  const std::string section = in.Str("replay section");
  if (section != kSection) {
    in.Fail("expected a replay memory section, found \"" + section + "\"");
  }
  const std::uint32_t version = in.U32("replay format version");
  if (version != kFormatVersion) {
    in.Fail("replay memory format version " + std::to_string(version) + ", this library reads " +
            std::to_string(kFormatVersion));
  }
  const std::uint32_t kind = in.U32("replay kind");
  if (kind != kUniformKind && kind != kPrioritizedKind) {
    in.Fail("unknown replay memory kind " + std::to_string(kind));
  }
  return kind;
}

ReplayMemory ReplayMemory::LoadStorage(ByteReader& in) {
  ReplayOptions o;
  o.capacity = in.I64("replay capacity");
  auto dim = [&](const char* field) {
    const std::int64_t v = in.I64(field);
    if (v < 0 || v > kMaxFloatsPerSlot) {
      in.Fail(std::string("bad ") + field + " " + std::to_string(v));
    }
    return static_cast<int>(v);
  };
  o.map_rows = dim("replay map_rows");
  o.frame_cols = dim("replay frame_cols");
  o.stack_depth = dim("replay stack_depth");
  o.vector_size = dim("replay vector_size");
  o.action_size = dim("replay action_size");
  try {
    o.Validate();
  } catch (const std::invalid_argument& e) {
    in.Fail(std::string("bad replay options: ") + e.what());
  }
  const std::int64_t written = in.I64("replay steps_written");
  if (written < 0) in.Fail("bad replay steps_written " + std::to_string(written));
  ReplayMemory m(o);
  m.written_ = written;
  m.held_ = std::min(written, o.capacity);
  const std::size_t n = static_cast<std::size_t>(m.held_);
  in.F32Array(m.frames_.data(), n * o.frame_size(), "replay frames");
  in.F32Array(m.vectors_.data(), n * o.vector_size, "replay vectors");
  in.F32Array(m.actions_.data(), n * o.action_size, "replay actions");
  in.F32Array(m.rewards_.data(), n, "replay rewards");
  in.U8Array(m.terminal_.data(), n, "replay terminal flags");
  in.U8Array(m.start_.data(), n, "replay start flags");
  // Consistency: flags 0/1, starts never terminal, finite values, and a
  // terminal step always followed by an episode start.
  for (std::size_t i = 0; i < n; ++i) {
    if (m.terminal_[i] > 1 || m.start_[i] > 1 || (m.start_[i] && m.terminal_[i])) {
      in.Fail("bad replay flags at slot " + std::to_string(i));
    }
    if (!std::isfinite(m.rewards_[i])) {
      in.Fail("non-finite replay reward at slot " + std::to_string(i));
    }
    if (!m.start_[i]) ++m.non_start_;
  }
  auto all_finite = [](const std::vector<float>& v) {
    return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
  };
  if (!all_finite(m.frames_) || !all_finite(m.vectors_) || !all_finite(m.actions_)) {
    in.Fail("non-finite values in the replay memory");
  }
  for (std::int64_t a = m.oldest(); a + 1 < written; ++a) {
    if (m.terminal_[m.SlotOf(a)] && !m.start_[m.SlotOf(a + 1)]) {
      in.Fail("replay step " + std::to_string(a + 1) + " continues a terminated episode");
    }
  }
  if (written > 0) {
    const std::int64_t last = m.SlotOf(written - 1);
    m.can_add_ = m.start_[last] || !m.terminal_[last];
  }
  return m;
}

ReplayMemory ReplayMemory::Load(ByteReader& in) {
  if (ReadKind(in) != kUniformKind) {
    in.Fail(
        "the replay memory is prioritized; load it as "
        "PrioritizedReplayMemory");
  }
  return LoadStorage(in);
}

}  // namespace uavrelay
