#include <stdexcept>

#include "simulation/integrators.hpp"

namespace cicada::runtime {

std::unique_ptr<Integrator> MakeIntegrator(const std::string& name, int n, RhsFn rhs, void* ctx,
                                           const IntegratorOptions& o, double major_step) {
  if (name == "rk4") return MakeRk4(n, rhs, ctx, o, major_step);
  if (name == "cvode") return MakeCvode(n, rhs, ctx, o);
  if (name == "arkode") return MakeArkode(n, rhs, ctx, o);
  throw std::invalid_argument("unknown integrator '" + name + "'");
}

}  // namespace cicada::runtime
