// Private to nmpc.cpp and nmpc_solve.cpp: the NLopt handle of an Nmpc (so nmpc.hpp needs no nlopt.h).
#pragma once

#include <nlopt.h>

#include "cicada/numerics/control/nmpc.hpp"

namespace cicada::numerics {

struct Nmpc::Nlopt {
  nlopt_opt opt = nullptr;
  Nlopt() = default;
  Nlopt(const Nlopt&) = delete;
  Nlopt& operator=(const Nlopt&) = delete;
  ~Nlopt() { if (opt) nlopt_destroy(opt); }
};

}  // namespace cicada::numerics
