#include <stdexcept>

#include "cicada/numerics/io/number_text.hpp"
#include "simulation/integrators.hpp"

namespace cicada::runtime {

std::string MaxStepRefusal(double t0, double t_end, double max_step) {
  if (!(max_step > 0) || !(t_end > t0)) return "";
  const double steps = (t_end - t0) / max_step;
  if (steps <= kMaxIntegratorSteps) return "";
  using numerics::NumberText;
  return "simulation.max_step = " + NumberText(max_step) + " needs at least " + NumberText(steps, 3) +
         " integrator steps over t_end - t0 = " + NumberText(t_end - t0) + ", more than the " +
         NumberText(kMaxIntegratorSteps) + " a run may take; raise max_step to at least " +
         NumberText((t_end - t0) / kMaxIntegratorSteps) + " (or 0 for no limit)";
}

std::unique_ptr<Integrator> MakeIntegrator(const std::string& name, int n, RhsFn rhs, void* ctx,
                                           const IntegratorOptions& o, double major_step) {
  if (name == "rk4") return MakeRk4(n, rhs, ctx, o, major_step);
  if (name == "cvode") return MakeCvode(n, rhs, ctx, o);
  if (name == "arkode") return MakeArkode(n, rhs, ctx, o);
  throw std::invalid_argument("unknown integrator '" + name + "'");
}

}  // namespace cicada::runtime
