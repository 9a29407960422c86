#pragma once
// SIGINT and SIGTERM during a long command: the first one only sets a flag, which the run polls
// (it then stops cleanly, writes what it finished and exits 128 + the signal); a second one more
// than a second later ends the process at once (one within a second is the same signal reaching
// the process twice, as a terminal's or `timeout`'s signal to the process group does).
namespace ppi::cli {

/// Installs the handlers for SIGINT and SIGTERM (idempotent).
void install_stop_signals();
/// The signal received since install_stop_signals() (SIGINT or SIGTERM), or 0.
int stop_signal();

}  // namespace ppi::cli
