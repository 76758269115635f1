#include "plugins/configure_check.hpp"

#include <memory>

#include "cicada/runtime/message_text.hpp"
#include "graph/model_service.hpp"

namespace cicada::runtime {

void CheckBlocksConfigure(const JsonDocument& doc, const Plan& plan, const std::string& who,
                          std::set<std::string>& seen, std::vector<Diagnostic>& errors) {
  for (const PlannedBlock& b : plan.blocks) {
    if (!b.factory) continue;
    const std::string params = b.params.dump();
    const std::string& type = b.factory->descriptor.name;
    std::string models;
    for (const PlannedModel& m : b.models) models += '\n' + m.slot + '\n' + m.factory->descriptor.name + '\n' + m.params.dump();
    if (!seen.insert(b.name + '\n' + type + '\n' + params + models).second) continue;
    const cicada_block_api* api = b.factory->api;
    const std::string at = PointerJoin("/components", b.name);
    const std::string prefix = (who.empty() ? "" : who + ": ") + "component '" + b.name + "' (" + type + ")";
    cicada_block h = nullptr;
    void* log_ctx = const_cast<char*>(b.name.c_str());  // the logger names the component
    if (api->create(PluginRegistry::HostInfo(), log_ctx, &h) < 0 || !h) {
      errors.push_back(doc.At(at, prefix + ": create failed"));
      continue;
    }
    if (api->configure(h, params.c_str()) < 0) errors.push_back(doc.At(at, prefix + " refuses its parameters: " + PluginMessage(api->last_error(h))));
    else if (!b.models.empty()) CheckModels(doc, b, api, h, at, prefix, errors);
    api->destroy(h);
  }
}

// Each model of a configured block: configured as run configures it, of the widths its slot takes,
// and accepted by the block's bind_models.
void CheckModels(const JsonDocument& doc, const PlannedBlock& b, const cicada_block_api* api, cicada_block h,
                 const std::string& at, const std::string& prefix, std::vector<Diagnostic>& errors) {
  std::vector<std::unique_ptr<ModelService>> services;
  std::vector<cicada_model_ref> refs;
  for (const PlannedModel& m : b.models) {
    const std::string mat = PointerJoin(PointerJoin(at, "models"), m.slot);
    try {
      services.push_back(std::make_unique<ModelService>(m));
    } catch (const std::exception& e) {
      errors.push_back(doc.At(PointerJoin(mat, "params"), prefix + ", slot '" + m.slot + "': " + e.what()));
      continue;
    }
    const ModelService& s = *services.back();
    if (s.inputs() != m.n_inputs || s.outputs() != m.n_outputs) {
      errors.push_back(doc.At(mat, prefix + ": model slot '" + m.slot + "' takes " + std::to_string(m.n_inputs) +
                                       " input(s) and " + std::to_string(m.n_outputs) + " output(s), but its model (" +
                                       m.factory->descriptor.name + ") has " + std::to_string(s.inputs()) + " and " +
                                       std::to_string(s.outputs())));
      continue;
    }
    refs.push_back(s.Ref());
  }
  if (refs.size() != b.models.size()) return;
  if (!CICADA_HAS_FIELD(api, cicada_block_api, bind_models) || !api->bind_models) {
    errors.push_back(doc.At(at, prefix + " declares model slots but has no bind_models"));
    return;
  }
  if (api->bind_models(h, static_cast<int32_t>(refs.size()), refs.data()) < 0)
    errors.push_back(doc.At(PointerJoin(at, "models"), prefix + " refuses its models: " + PluginMessage(api->last_error(h))));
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
  if (api->configure(h, p.c_str()) < 0) errors.push_back(doc.At(pointer, prefix + " refuses its parameters: " + PluginMessage(api->last_error(h))));
  api->destroy(h);
}

}  // namespace cicada::runtime
