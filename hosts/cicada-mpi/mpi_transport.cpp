#include "mpi_transport.hpp"

#include <algorithm>
#include <chrono>
#include <climits>
#include <thread>

#include <mpi.h>
#ifdef __linux__
#include <sched.h>
#endif

#include "cicada/runtime/diagnostics.hpp"
#include "cicada/runtime/interrupt.hpp"

namespace cicada::host {

MpiSession::MpiSession(int& argc, char**& argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
}

MpiSession::~MpiSession() { MPI_Finalize(); }

MpiTransport::MpiTransport() {
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  char name[MPI_MAX_PROCESSOR_NAME] = "";
  int len = 0;
  MPI_Get_processor_name(name, &len);
  host_.assign(name, static_cast<size_t>(len));
}

void MpiTransport::Send(int to, const std::string& bytes) {
  if (bytes.size() > static_cast<size_t>(INT_MAX))
    throw runtime::RunError("distributed run: a message of " + std::to_string(bytes.size()) + " bytes is over MPI's 2 GB");
  // MPI's errors are fatal (MPI_ERRORS_ARE_FATAL): mpirun ends the job and names the rank.
  MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, to, 0, MPI_COMM_WORLD);
}

namespace {

// Waits until a message from `from` is there. Open MPI's blocking probe spins its core at 100 %
// for as long as it waits, taking it from the ranks (and threads) that work whenever the machine
// has more of them than cores. So: poll for the first 200 us (the answer of a cheap batch comes
// that soon), then sleep between polls, 20 us growing to 200 us (so a rank waiting for the
// next batch starts it within about 0.2 ms, while its polls cost well under 1 % of a core).
// Rank 0 also stops waiting on a stop signal (interrupt.hpp): when a rank dies, mpirun sends the
// others SIGTERM before SIGKILL, and rank 0 then unwinds and removes its half-written run folder
// instead of being killed with it.
MPI_Status WaitFor(int from, bool root) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto nap = std::chrono::microseconds(20);
  MPI_Status status;
  int arrived = 0;
  while (true) {
    MPI_Iprobe(from, 0, MPI_COMM_WORLD, &arrived, &status);
    if (arrived) return status;
    if (root) runtime::ThrowIfStopRequested();
    if (Clock::now() - start < std::chrono::microseconds(200)) continue;
    std::this_thread::sleep_for(nap);
    nap = std::min(nap * 2, std::chrono::microseconds(200));
  }
}

}  // namespace

std::string MpiTransport::Receive(int from) {
  MPI_Status status = WaitFor(from, rank_ == 0);
  int n = 0;
  MPI_Get_count(&status, MPI_BYTE, &n);
  std::string bytes(static_cast<size_t>(n), '\0');
  MPI_Recv(bytes.data(), n, MPI_BYTE, from, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return bytes;
}

int MpiTransport::cpus() const {
#ifdef __linux__
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return CPU_COUNT(&set);
#endif
  return 0;
}

bool MpiTransport::Poll(int& from) {
  int arrived = 0;
  MPI_Status status;
  MPI_Iprobe(MPI_ANY_SOURCE, 0, MPI_COMM_WORLD, &arrived, &status);
  if (arrived) from = status.MPI_SOURCE;
  return arrived != 0;
}

}  // namespace cicada::host
