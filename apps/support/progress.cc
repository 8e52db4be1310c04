#include "support/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "support/number_format.h"

namespace derrick::app {

ProgressPrinter::ProgressPrinter(std::string label, ProgressOptions options, std::FILE* stream)
    : label_(std::move(label)), options_(options), stream_(stream), hooks_(CurrentEmbeddingHooks()) {
  if (hooks_ != nullptr && hooks_->progress) {
    // An embedder's callback takes whole lines, at its own pace, quiet or not.
    enabled_ = true;
    redraw_ = false;
    interval_s_ = hooks_->progress_interval_s;
    return;
  }
  hooks_ = nullptr;
  const bool terminal = stream_ != nullptr && ::isatty(::fileno(stream_)) == 1;
  enabled_ = stream_ != nullptr && !options_.quiet;
  redraw_ = terminal;
  interval_s_ = terminal || options_.force ? options_.min_interval_s : options_.piped_interval_s;
}

ProgressPrinter::~ProgressPrinter() { Finish(); }

void ProgressPrinter::Update(std::string_view message) {
  ThrowIfStopRequested();
  std::lock_guard<std::mutex> lock(mutex_);
  if (!enabled_ || finished_) return;
  const double now = Now();
  if (printed_ && now - last_print_s_ < interval_s_) return;
  last_print_s_ = now;
  Print(message, /*final_line=*/false);
}

void ProgressPrinter::Iteration(long iteration, double cost) {
  ThrowIfStopRequested();
  if (!enabled_) return;  // Skip the formatting in the common non-terminal case.
  Update("iteration " + std::to_string(iteration) + "  cost " + FormatNumber(cost, 6));
}

void ProgressPrinter::Fraction(long done, long total, std::string_view message) {
  ThrowIfStopRequested();
  if (!enabled_ || total <= 0) return;
  const double f = std::clamp(static_cast<double>(done) / static_cast<double>(total), 0.0, 1.0);
  std::string text;
  if (redraw_) {
    constexpr int kWidth = 20;
    const int filled = static_cast<int>(std::lround(f * kWidth));
    text += '[';
    text.append(static_cast<size_t>(filled), '#').append(static_cast<size_t>(kWidth - filled), '-').append("] ");
  }
  text += std::to_string(static_cast<int>(std::lround(100.0 * f))) + " %  " + std::string(message);
  const double elapsed = Now();
  if (done > 0 && done < total) text += "  ~" + FormatNumber(elapsed * (1.0 - f) / f, 2) + " s left";
  Update(text);
}

void ProgressPrinter::Finish(std::string_view message) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!enabled_ || finished_) return;
  finished_ = true;
  if (!message.empty()) {
    Print(message, /*final_line=*/true);
  } else if (printed_ && redraw_ && hooks_ == nullptr) {
    std::fputc('\n', stream_);  // Leave the last progress line visible; later output starts below.
    std::fflush(stream_);
  }
}

void ProgressPrinter::Print(std::string_view message, bool final_line) {
  std::string line = label_ + ": " + std::string(message) + " [" +
                     FormatNumber(Now(), 3) + " s]";
  if (hooks_ != nullptr) {
    hooks_->progress(line);
    printed_ = true;
    return;
  }
  // "\033[K" clears what a longer previous line left to the right of the cursor.
  if (redraw_) line = "\r" + line + "\033[K";
  if (!redraw_ || final_line) line += '\n';
  std::fputs(line.c_str(), stream_);
  std::fflush(stream_);
  printed_ = true;
}

}  // namespace derrick::app
