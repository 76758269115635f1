// Private: the constructors behind MakeIntegrator.
#pragma once
#include "cicada/runtime/integrator.hpp"

namespace cicada::runtime {
std::unique_ptr<Integrator> MakeRk4(int n, RhsFn rhs, void* ctx, const IntegratorOptions& o, double major_step);
std::unique_ptr<Integrator> MakeRk4WithEvents(int n, RhsFn rhs, void* ctx, const IntegratorOptions& o,
                                              double major_step);
std::unique_ptr<Integrator> MakeCvode(int n, RhsFn rhs, void* ctx, const IntegratorOptions& o);
std::unique_ptr<Integrator> MakeArkode(int n, RhsFn rhs, void* ctx, const IntegratorOptions& o);
}  // namespace cicada::runtime
