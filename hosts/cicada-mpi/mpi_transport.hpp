// The Transport of a distributed run over MPI (distribution.hpp): one byte message per call on
// MPI_COMM_WORLD, only from the main thread (worker threads never call MPI: MPI_THREAD_FUNNELED).
#pragma once

#include <string>

#include "cicada/runtime/distribution.hpp"

namespace cicada::host {

// MPI_Init_thread in the constructor, MPI_Finalize in the destructor.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

class MpiTransport : public runtime::Transport {
 public:
  MpiTransport();
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  std::string host() const override { return host_; }
  void Send(int to, const std::string& bytes) override;
  std::string Receive(int from) override;
  bool Poll(int& from) override;
  int cpus() const override;

 private:
  int rank_ = 0, size_ = 1;
  std::string host_;
};

}  // namespace cicada::host
