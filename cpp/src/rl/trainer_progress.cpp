// The training progress display (trainer_progress.hpp).
#include "rl/trainer_progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <utility>

namespace uavrelay::rl::internal {

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--";
  const auto s = static_cast<long long>(std::llround(seconds));
  char buf[32];
  if (s >= 3600) {
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", s / 3600, (s / 60) % 60);
  } else if (s >= 60) {
    std::snprintf(buf, sizeof buf, "%lldm%02llds", s / 60, s % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%llds", s);
  }
  return buf;
}

ProgressReporter::ProgressReporter(ProgressMode mode, bool is_terminal,
                                   std::function<void(const std::string&)> writer,
                                   std::string label, std::int64_t first_episode,
                                   std::int64_t total_episodes)
    : mode_(mode == ProgressMode::kAuto ? (is_terminal ? ProgressMode::kBar : ProgressMode::kLines)
                                        : mode),
      writer_(std::move(writer)),
      label_(std::move(label)),
      first_episode_(first_episode),
      total_episodes_(total_episodes),
      start_(std::chrono::steady_clock::now()) {}

std::string ProgressReporter::Line(const EpisodeRecord& r) const {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double done = static_cast<double>(r.episode - first_episode_);
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const double eta = rate > 0 ? (total_episodes_ - r.episode) / rate : NAN;
  const double recent = std::accumulate(recent_.begin(), recent_.end(), 0.0) /
                        std::max<std::size_t>(1, recent_.size());
  char buf[256];
  std::string bar;
  if (mode_ == ProgressMode::kBar) {
    constexpr int kWidth = 20;
    const int filled =
        static_cast<int>(kWidth * r.episode / std::max<std::int64_t>(1, total_episodes_));
    bar = "[" + std::string(filled, '#') + std::string(kWidth - filled, '.') + "] ";
  }
  std::snprintf(buf, sizeof buf,
                "%s %s%lld/%lld ep | return %.3f (last %zu: %.3f) | %.2f ep/s | ETA %s",
                label_.c_str(), bar.c_str(), static_cast<long long>(r.episode),
                static_cast<long long>(total_episodes_), r.episode_return, recent_.size(), recent,
                rate, FormatDuration(eta).c_str());
  std::string line = buf;
  if (std::isfinite(r.eval_return)) {
    std::snprintf(buf, sizeof buf, " | eval %.3f", r.eval_return);
    line += buf;
  }
  return line;
}

void ProgressReporter::Episode(const EpisodeRecord& r) {
  if (mode_ == ProgressMode::kNone || !writer_) return;
  recent_.push_back(r.episode_return);
  if (recent_.size() > 10) recent_.pop_front();
  if (mode_ == ProgressMode::kBar) {
    writer_("\r" + Line(r) + "\x1b[K");
    bar_open_ = true;
    return;
  }
  const std::int64_t every = std::max<std::int64_t>(1, total_episodes_ / 20);
  if (r.episode % every == 0 || r.episode == total_episodes_) writer_(Line(r) + "\n");
}

void ProgressReporter::Message(const std::string& text) {
  if (mode_ == ProgressMode::kNone || !writer_) return;
  Finish();
  writer_(text + "\n");
}

void ProgressReporter::Finish() {
  if (bar_open_ && writer_) writer_("\n");
  bar_open_ = false;
}

}  // namespace uavrelay::rl::internal
