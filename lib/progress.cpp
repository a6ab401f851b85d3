#include "lib/progress.hpp"

#include <unistd.h>

#include <algorithm>

namespace mice {

ProgressBar::ProgressBar(std::string label, std::int64_t total, std::string unit, bool force)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(std::max<std::int64_t>(total, 1)),
      enabled_(force || isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

void ProgressBar::update(std::int64_t done, const std::string& extra) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (std::chrono::duration<double>(now - last_draw_).count() < 0.2 && done < total_) return;
  last_draw_ = now;
  draw(done, extra);
}

void ProgressBar::finish(const std::string& extra) {
  if (!enabled_) return;
  draw(total_, extra);
  std::fputc('\n', stderr);
}

void ProgressBar::draw(std::int64_t done, const std::string& extra) {
  // Rate since start and the remaining time at that rate.
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : 0.0;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(kWidth * std::min<double>(1.0, double(done) / total_));
  std::string bar(filled, '#');
  bar.append(kWidth - filled, '.');
  const int eta_s = static_cast<int>(eta);
  std::fprintf(stderr, "\r%s [%s] %lld/%lld  %.3g %s/s  ETA %02d:%02d  %s\033[K", label_.c_str(),
               bar.c_str(), static_cast<long long>(done), static_cast<long long>(total_), rate,
               unit_.c_str(), eta_s / 60, eta_s % 60, extra.c_str());
  std::fflush(stderr);
}

}  // namespace mice
