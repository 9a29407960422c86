#pragma once
// The processes of an `mpirun -n K ppi ...` job. ppi built with Open MPI (libopenmpi-dev found at
// configure time: PPI_HAVE_MPI) and started by mpirun has K ranks; otherwise — built without MPI,
// or started without mpirun — one. Rank 0 writes every file; the others run their share of the
// trials and send what they produce to rank 0 as text messages (engine/distributed_run.hpp).
// MPI is initialised only under mpirun (its environment says so), so a plain `ppi` never pays for it.
// Calls are serialised by the caller: at any moment at most one thread of a process calls into
// Ranks (MPI_THREAD_SERIALIZED).
#include <string>

namespace ppi {

/// This process's place in the job. A process-wide singleton: MPI allows one initialisation.
class Ranks {
 public:
  /// Initialises MPI when started by mpirun (and ppi has MPI); call once, first thing in main.
  /// Throws std::runtime_error when MPI cannot give the thread support ppi needs.
  static void init(int& argc, char**& argv);
  /// Finalises MPI (idempotent; also registered with atexit by init).
  static void finalize();
  static int rank();
  static int size();
  static bool distributed() { return size() > 1; }
  /// True when this build has MPI at all (for messages: "built without Open MPI").
  static bool available();

  /// Rank 0's `text` on every rank (collective: every rank calls it; the others' argument is ignored).
  static std::string broadcast(const std::string& text);
  /// Sends `text` to rank 0 (from a rank other than 0).
  static void send_to_root(const std::string& text);
  /// On rank 0: the next message from any other rank; `from` is its rank.
  static std::string receive(int& from);
  /// Ends the whole job at once (every rank) with `code`: for an error one rank cannot recover from.
  [[noreturn]] static void abort(int code);
};

}  // namespace ppi
