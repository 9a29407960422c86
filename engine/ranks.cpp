#include "engine/ranks.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <stdexcept>

#ifdef PPI_HAVE_MPI
#include <mpi.h>
#endif

namespace ppi {
namespace {

int g_rank = 0;
int g_size = 1;

#ifdef PPI_HAVE_MPI
bool g_initialised = false;
constexpr int kTag = 17;

/// mpirun (Open MPI's launcher, or a PMIx launcher such as srun) sets these in every rank.
bool launched_by_mpirun() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMIX_RANK") != nullptr;
}
#endif

}  // namespace

void Ranks::init(int& argc, char**& argv) {
#ifdef PPI_HAVE_MPI
  if (g_initialised || !launched_by_mpirun()) return;
  int provided = 0;
  if (MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS)
    throw std::runtime_error("MPI_Init_thread failed");
  g_initialised = true;
  std::atexit(&Ranks::finalize);
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    g_initialised = false;
    throw std::runtime_error("this MPI library cannot serve a threaded program (MPI_THREAD_SERIALIZED)");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
#else
  (void)argc;
  (void)argv;
#endif
}

void Ranks::finalize() {
#ifdef PPI_HAVE_MPI
  if (!g_initialised) return;
  g_initialised = false;
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
#endif
}

int Ranks::rank() { return g_rank; }
int Ranks::size() { return g_size; }

bool Ranks::available() {
#ifdef PPI_HAVE_MPI
  return true;
#else
  return false;
#endif
}

std::string Ranks::broadcast(const std::string& text) {
#ifdef PPI_HAVE_MPI
  if (g_size == 1) return text;
  unsigned long long n = text.size();
  MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  std::string out = g_rank == 0 ? text : std::string(n, '\0');
  // In pieces: MPI counts are ints.
  constexpr unsigned long long kPiece = 1ULL << 30;
  for (unsigned long long at = 0; at < n; at += kPiece)
    MPI_Bcast(out.data() + at, static_cast<int>(std::min(kPiece, n - at)), MPI_CHAR, 0, MPI_COMM_WORLD);
  return out;
#else
  return text;
#endif
}

void Ranks::send_to_root(const std::string& text) {
#ifdef PPI_HAVE_MPI
  if (text.size() > static_cast<std::size_t>(INT32_MAX)) throw std::runtime_error("a message to rank 0 is over 2 GiB");
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, 0, kTag, MPI_COMM_WORLD);
#else
  (void)text;
  throw std::logic_error("Ranks::send_to_root without MPI");
#endif
}

std::string Ranks::receive(int& from) {
#ifdef PPI_HAVE_MPI
  MPI_Status status;
  MPI_Probe(MPI_ANY_SOURCE, kTag, MPI_COMM_WORLD, &status);
  int n = 0;
  MPI_Get_count(&status, MPI_CHAR, &n);
  std::string out(static_cast<std::size_t>(n), '\0');
  MPI_Recv(out.data(), n, MPI_CHAR, status.MPI_SOURCE, kTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  from = status.MPI_SOURCE;
  return out;
#else
  from = -1;
  throw std::logic_error("Ranks::receive without MPI");
#endif
}

void Ranks::abort(int code) {
#ifdef PPI_HAVE_MPI
  if (g_initialised) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::cerr << std::flush;
  std::_Exit(code);
}

}  // namespace ppi
