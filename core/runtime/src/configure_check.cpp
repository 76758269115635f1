#include "configure_check.hpp"

namespace cicada::runtime {

void CheckBlocksConfigure(const JsonDocument& doc, const Plan& plan, const std::string& who,
                          std::set<std::string>& seen, std::vector<Diagnostic>& errors) {
  for (const PlannedBlock& b : plan.blocks) {
    if (!b.factory) continue;
    const std::string params = b.params.dump();
    const std::string& type = b.factory->descriptor.name;
    if (!seen.insert(b.name + '\n' + type + '\n' + params).second) continue;
    const cicada_block_api* api = b.factory->api;
    const std::string at = PointerJoin("/components", b.name);
    const std::string prefix = (who.empty() ? "" : who + ": ") + "component '" + b.name + "' (" + type + ")";
    cicada_block h = nullptr;
    void* log_ctx = const_cast<char*>(b.name.c_str());  // the logger names the component
    if (api->create(PluginRegistry::HostInfo(), log_ctx, &h) < 0 || !h) {
      errors.push_back(doc.At(at, prefix + ": create failed"));
      continue;
    }
    if (api->configure(h, params.c_str()) < 0) errors.push_back(doc.At(at, prefix + " refuses its parameters: " + api->last_error(h)));
    api->destroy(h);
  }
}

void CheckOptimizerConfigure(const JsonDocument& doc, const std::string& pointer, const OptimizerFactory& factory,
                             const Json& params, std::vector<Diagnostic>& errors) {
  const cicada_optimizer_api* api = factory.api;
  const std::string prefix = "optimizer '" + factory.descriptor.name + "'";
  cicada_optimizer h = nullptr;
  static char log_name[] = "optimizer";  // the logger's context is a name
  if (api->create(PluginRegistry::HostInfo(), log_name, &h) < 0 || !h) {
    errors.push_back(doc.At(pointer, prefix + ": create failed"));
    return;
  }
  const std::string p = params.dump();
  if (api->configure(h, p.c_str()) < 0) errors.push_back(doc.At(pointer, prefix + " refuses its parameters: " + api->last_error(h)));
  api->destroy(h);
}

}  // namespace cicada::runtime
