#include "app/progress.hpp"

#include <fmt/format.h>

#include <cmath>

namespace ppi::cli {

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long long s = std::llround(seconds);
  if (s < 60) return fmt::format("{}s", s);
  if (s < 3600) return fmt::format("{}m{:02}s", s / 60, s % 60);
  return fmt::format("{}h{:02}m", s / 3600, (s % 3600) / 60);
}

Progress::Progress(std::ostream& out, bool terminal, int trials, long long iterations, std::string prefix)
    : out_(out), terminal_(terminal), trials_(trials), iterations_(iterations), prefix_(std::move(prefix)) {
  if (!terminal_) return;
  ticker_ = std::thread([this] {
    std::unique_lock<std::mutex> g(lock_);
    while (!stopping_) {
      draw_locked();
      wake_.wait_for(g, std::chrono::seconds(1));
    }
  });
}

Progress::~Progress() { finish(); }

double Progress::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::string Progress::status_line(double elapsed) const {
  long long done = 0;
  for (const auto& [t, n] : progress_) done += n;
  const double total = static_cast<double>(trials_) * static_cast<double>(iterations_);
  // Time left from the interactions done so far (trials in parallel count together).
  const std::string left = done > 0 ? "~" + format_duration(elapsed * (total - static_cast<double>(done)) / static_cast<double>(done)) + " left"
                                    : "time left: after the first update";
  std::string line = fmt::format("ppi infer  trial {}/{}  n {}/{}", std::max(last_trial_, 1), trials_, last_n_, iterations_);
  line += have_return_ ? fmt::format("  test return {:.3g} ± {:.2g}", last_return_.mean, last_return_.ci95) : "  test return -";
  line += fmt::format("  updates {}  trials done {}/{}  {} elapsed  {}", updates_, trials_done_, trials_, format_duration(elapsed), left);
  return line;
}

std::string Progress::update_line(const UpdateRecord& row) const {
  return fmt::format("  {}trial {}/{} update {:>3}  n = {:>6}  expert steps {:>5}  test return {:.3g} ± {:.2g}  ({:.1f} s)", prefix_, row.trial,
                     trials_, row.update, row.n, row.expert_steps, row.test_return.mean, row.test_return.ci95,
                     row.seconds_inference + row.seconds_planning + row.seconds_test);
}

void Progress::draw_locked() {
  // \r, the line, then "erase to the end of the line" so a shorter line leaves nothing behind.
  out_ << '\r' << status_line(elapsed()) << "\x1b[K" << std::flush;
}

void Progress::update(const UpdateRecord& row) {
  std::lock_guard<std::mutex> g(lock_);
  progress_[row.trial] = row.n;
  ++updates_;
  last_trial_ = row.trial;
  last_n_ = row.n;
  last_return_ = row.test_return;
  have_return_ = true;
  if (terminal_)
    draw_locked();
  else
    out_ << update_line(row) << '\n' << std::flush;
}

void Progress::restore(int trial, long long n, bool complete) {
  std::lock_guard<std::mutex> g(lock_);
  progress_[trial] = complete ? iterations_ : n;
  trials_done_ += complete ? 1 : 0;
}

void Progress::trial_done(int trial) {
  std::lock_guard<std::mutex> g(lock_);
  progress_[trial] = iterations_;
  ++trials_done_;
  if (terminal_) draw_locked();
}

void Progress::note(const std::string& text) {
  std::lock_guard<std::mutex> g(lock_);
  if (terminal_) out_ << "\r\x1b[K";
  out_ << text << '\n';
  if (terminal_ && !stopping_) draw_locked();
  out_ << std::flush;
}

void Progress::finish() {
  {
    std::lock_guard<std::mutex> g(lock_);
    if (stopping_) return;
    stopping_ = true;
    if (terminal_) out_ << "\r\x1b[K" << std::flush;
  }
  wake_.notify_all();
  if (ticker_.joinable()) ticker_.join();
}

}  // namespace ppi::cli
