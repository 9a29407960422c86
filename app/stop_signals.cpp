#include "app/stop_signals.hpp"

#include <csignal>
#include <ctime>

namespace ppi::cli {
namespace {

volatile std::sig_atomic_t g_signal = 0;
volatile double g_first = 0;  // CLOCK_MONOTONIC seconds of the first signal

double monotonic_seconds() {  // clock_gettime is async-signal-safe
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

extern "C" void on_stop_signal(int sig) {
  if (g_signal == 0) {
    g_first = monotonic_seconds();
    g_signal = sig;
    return;
  }
  // A second signal ends the process at once — unless it is the same keystroke or kill reaching
  // us twice (a terminal or `timeout` signals the whole process group as well as the process).
  if (monotonic_seconds() - g_first < 1.0) return;
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

void install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaddset(&sa.sa_mask, SIGINT);  // one handler at a time: g_first is not a sig_atomic_t
  sigaddset(&sa.sa_mask, SIGTERM);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int stop_signal() { return g_signal; }

}  // namespace ppi::cli
