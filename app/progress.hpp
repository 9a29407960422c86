#pragma once
// What `ppi infer` shows on stderr while it runs. On a terminal: one line redrawn in place, about
// once a second (trial i/T, interactions n/N, the last test return, updates done, time elapsed
// and an estimate of the time left). Elsewhere (CI, pipes, files): a plain line per finished
// update, no control codes. Thread-safe: updates arrive from the experiment's trial threads.
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <ostream>
#include <string>
#include <thread>

#include "engine/experiment.hpp"

namespace ppi::cli {

/// The live progress display of one run.
class Progress {
 public:
  /// `terminal`: redraw one line (and start the once-a-second ticker); else a line per update,
  /// each after `prefix` (a sweep cell's name when several runs share the screen).
  Progress(std::ostream& out, bool terminal, int trials, long long iterations, std::string prefix = {});
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void update(const UpdateRecord& row);
  /// A resumed trial's progress so far (n interactions, or complete), counted without a line.
  void restore(int trial, long long n, bool complete);
  void trial_done(int trial);
  /// A one-off message on its own line (the progress line, if any, is redrawn below it).
  void note(const std::string& text);
  /// Clears the terminal line and stops the ticker; called before the final output.
  void finish();

  /// The terminal line's text for the current state, at `elapsed` seconds (tests).
  std::string status_line(double elapsed) const;
  /// The plain line of one finished update (tests).
  std::string update_line(const UpdateRecord& row) const;

 private:
  void draw_locked();
  double elapsed() const;

  std::ostream& out_;
  const bool terminal_;
  const int trials_;
  const long long iterations_;
  const std::string prefix_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  mutable std::mutex lock_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::map<int, long long> progress_;  ///< trial → interactions at its last update (N when done)
  int updates_ = 0;
  int trials_done_ = 0;
  int last_trial_ = 0;
  long long last_n_ = 0;
  MeanCi last_return_;
  bool have_return_ = false;
  std::thread ticker_;
};

/// "3m12s", "1h04m", "42s".
std::string format_duration(double seconds);

}  // namespace ppi::cli
