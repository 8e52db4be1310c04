#include "support/progress.h"

#include <unistd.h>

#include <utility>

#include "support/number_format.h"

namespace derrick::app {

ProgressPrinter::ProgressPrinter(std::string label, ProgressOptions options, std::FILE* stream)
    : label_(std::move(label)), options_(options), stream_(stream) {
  const bool terminal = stream_ != nullptr && ::isatty(::fileno(stream_)) == 1;
  enabled_ = stream_ != nullptr && !options_.quiet && (terminal || options_.force);
  redraw_ = terminal;
}

ProgressPrinter::~ProgressPrinter() { Finish(); }

void ProgressPrinter::Update(std::string_view message) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!enabled_ || finished_) return;
  const double now = stopwatch_.ElapsedSeconds();
  if (printed_ && now - last_print_s_ < options_.min_interval_s) return;
  last_print_s_ = now;
  Print(message, /*final_line=*/false);
}

void ProgressPrinter::Iteration(long iteration, double cost) {
  if (!enabled_) return;  // Skip the formatting in the common non-terminal case.
  Update("iteration " + std::to_string(iteration) + "  cost " + FormatNumber(cost, 6));
}

void ProgressPrinter::Finish(std::string_view message) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!enabled_ || finished_) return;
  finished_ = true;
  if (!message.empty()) {
    Print(message, /*final_line=*/true);
  } else if (printed_ && redraw_) {
    std::fputc('\n', stream_);  // Leave the last progress line visible; later output starts below.
    std::fflush(stream_);
  }
}

void ProgressPrinter::Print(std::string_view message, bool final_line) {
  std::string line = label_ + ": " + std::string(message) + " [" +
                     FormatNumber(stopwatch_.ElapsedSeconds(), 3) + " s]";
  // "\033[K" clears what a longer previous line left to the right of the cursor.
  if (redraw_) line = "\r" + line + "\033[K";
  if (!redraw_ || final_line) line += '\n';
  std::fputs(line.c_str(), stream_);
  std::fflush(stream_);
  printed_ = true;
}

}  // namespace derrick::app
