#include "mpi_transport.hpp"

#include <climits>

#include <mpi.h>

#include "cicada/runtime/diagnostics.hpp"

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

std::string MpiTransport::Receive(int from) {
  MPI_Status status;
  MPI_Probe(from, 0, MPI_COMM_WORLD, &status);
  int n = 0;
  MPI_Get_count(&status, MPI_BYTE, &n);
  std::string bytes(static_cast<size_t>(n), '\0');
  MPI_Recv(bytes.data(), n, MPI_BYTE, from, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return bytes;
}

}  // namespace cicada::host
