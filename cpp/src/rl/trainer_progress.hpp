// Internal: the training progress display of the Trainer (trainer.hpp).
//   bar    one line redrawn with '\r' after every episode:
//          "etd3 seed 0 [#########.....]  120/500 ep | reward 0.512 (last 10: 0.498) | 2.1 ep/s |
//          ETA 3m01s"
//   lines  the same text, one plain line every max(1, episodes / 20)
//          episodes and after the last one (logs, CI, notebooks)
// Finish() ends the bar's line.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <string>

#include "uavrelay/rl/trainer.hpp"

namespace uavrelay::rl::internal {

class ProgressReporter {
 public:
  // `mode` kAuto is resolved with `is_terminal`; `writer` receives the text.
  ProgressReporter(ProgressMode mode, bool is_terminal,
                   std::function<void(const std::string&)> writer, std::string label,
                   std::int64_t first_episode, std::int64_t total_episodes);
  // After a training episode.
  void Episode(const EpisodeRecord& record);
  // A one-off message on its own line (the bar is ended first).
  void Message(const std::string& text);
  void Finish();
  ProgressMode mode() const { return mode_; }

 private:
  std::string Line(const EpisodeRecord& record) const;

  ProgressMode mode_;
  std::function<void(const std::string&)> writer_;
  std::string label_;
  std::int64_t first_episode_, total_episodes_;
  std::chrono::steady_clock::time_point start_;
  std::deque<double> recent_;  // returns of the last 10 episodes
  bool bar_open_ = false;
};

// "3m01s", "1h02m", "12s".
std::string FormatDuration(double seconds);

}  // namespace uavrelay::rl::internal
