#pragma once
// Runs the ppi executable built beside the tests and captures its streams and exit status.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

struct RunResult {
  int status = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// An empty directory `name_PID` under the temp directory (emptied first when it exists).
inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// Runs the shell command `cmd` with stdin /dev/null and captures its streams and status.
inline RunResult run_command(const std::string& cmd) {
  static int counter = 0;
  const auto dir = std::filesystem::temp_directory_path();
  const auto tag = std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const auto out = dir / ("ppi_out_" + tag), err = dir / ("ppi_err_" + tag);
  const int raw = std::system((cmd + " </dev/null >" + out.string() + " 2>" + err.string()).c_str());
  RunResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  r.out = slurp(out);
  r.err = slurp(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

/// `args` is appended to the command line as is (the shell splits it); stdin is /dev/null.
inline RunResult run_ppi(const std::string& args) { return run_command(std::string(PPI_EXE) + " " + args); }

/// Writes `text` to DIR/NAME and returns the path.
inline std::filesystem::path write_file_in(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  const auto p = dir / name;
  std::ofstream(p) << text;
  return p;
}

/// Runs `ppi ARGS` and SIGKILLs it after `seconds` (no chance to clean up); the exit status.
inline int run_and_kill(const std::string& args, double seconds) {
  const std::string cmd = "timeout -s KILL " + std::to_string(seconds) + " " + std::string(PPI_EXE) + " " + args +
                          " </dev/null >/dev/null 2>&1";
  const int raw = std::system(cmd.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
}

/// A fixed pseudo-random sequence in [0, 1) (kill points a test draws the same way every time).
class FixedSequence {
 public:
  explicit FixedSequence(std::uint64_t seed) : state_(seed) {}
  double next() {
    state_ = state_ * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state_ >> 11) * 0x1.0p-53;
  }

 private:
  std::uint64_t state_;
};
