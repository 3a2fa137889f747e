// ProgressBar: a one-line progress display for long tool runs.
//
// Draws on stderr only when stderr is a terminal, so logs and pipes stay
// clean. Redraws at most every 100 ms. Not thread-safe.
#ifndef ENGRAM_TOOLS_EVAL_PROGRESS_BAR_H_
#define ENGRAM_TOOLS_EVAL_PROGRESS_BAR_H_

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace engram::tools {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label)
      : label_(std::move(label)), enabled_(isatty(fileno(stderr)) != 0) {}
  ~ProgressBar() { Finish(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// Shows `done` of `total` (total > 0), with an optional note.
  void Update(long done, long total, const std::string& note = "") {
    if (!enabled_ || total <= 0) return;
    const auto now = std::chrono::steady_clock::now();
    if (done < total && drawn_ &&
        now - last_ < std::chrono::milliseconds(100)) {
      return;
    }
    last_ = now;
    drawn_ = true;
    constexpr int kWidth = 30;
    const double fraction =
        static_cast<double>(done) / static_cast<double>(total);
    const int filled = static_cast<int>(fraction * kWidth);
    std::string bar(static_cast<size_t>(filled), '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "\r%s [%s] %ld/%ld %s\033[K", label_.c_str(),
                 bar.c_str(), done, total, note.c_str());
    std::fflush(stderr);
  }

  /// Ends the line (once).
  void Finish() {
    if (enabled_ && drawn_) std::fputc('\n', stderr);
    drawn_ = false;
  }

 private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace engram::tools

#endif  // ENGRAM_TOOLS_EVAL_PROGRESS_BAR_H_
