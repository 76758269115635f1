#include "exported_component.hpp"

#include <dlfcn.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "resource_path.hpp"

namespace cicada::fmi_export {

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

namespace {

// The plugin's table for `component`, or nullptr with the reason in *why.
const cicada_block_api* FindBlock(void* library, const cicada_host_info& host, const std::string& component,
                                  std::string* why) {
  auto entry = reinterpret_cast<cicada_plugin_entry_fn>(dlsym(library, CICADA_PLUGIN_ENTRY_SYMBOL));
  if (!entry) return *why = "the library has no " + std::string(CICADA_PLUGIN_ENTRY_SYMBOL), nullptr;
  cicada_plugin_info info{};
  info.struct_size = sizeof info;
  info.abi_version = CICADA_ABI_VERSION;
  if (entry(&host, &info) != CICADA_OK)
    return *why = std::string("the plugin refused this host: ") + (info.message ? info.message : "no reason given"), nullptr;
  for (int32_t i = 0; i < info.n_blocks; ++i)
    if (info.blocks[i] && info.blocks[i]->name && component == info.blocks[i]->name) return info.blocks[i];
  return *why = "the library provides no component '" + component + "'", nullptr;
}

}  // namespace

ExportedComponent::ExportedComponent(const fmi2CallbackFunctions* callbacks, std::string name, bool logging_on)
    : callbacks_(callbacks), name_(std::move(name)), logging_on_(logging_on) {
  host_.struct_size = sizeof host_;
  host_.abi_version = CICADA_ABI_VERSION;
  host_.abi_min_version = CICADA_ABI_VERSION & 0xFFFF0000u;  // every minor of this major
  host_.log = &ExportedComponent::HostLog;
}

ExportedComponent* ExportedComponent::Create(fmi2String instance_name, fmi2String guid, fmi2String resource_location,
                                             const fmi2CallbackFunctions* callbacks, bool logging_on) {
  if (!callbacks || !callbacks->logger) return nullptr;  // the standard requires a logger
  auto* c = new ExportedComponent(callbacks, instance_name ? instance_name : "", logging_on);
  const std::string resources = ResourcePath(resource_location ? resource_location : "");
  if (resources.empty()) {
    c->Log(fmi2Error, "logStatusError", "fmuResourceLocation '" + std::string(resource_location ? resource_location : "") +
                                            "' is not a file URI (file:///...)");
  } else if (c->Load(resources)) {
    if (guid && c->manifest_.guid == guid) return c;
    c->Log(fmi2Error, "logStatusError", "wrong GUID '" + std::string(guid ? guid : "") + "' (this FMU's is " +
                                            c->manifest_.guid + ")");
  }
  delete c;
  return nullptr;
}

bool ExportedComponent::Load(const std::string& resources) {
  const std::string manifest_path = resources + "/" + kManifestName;
  try {
    std::ifstream in(manifest_path);
    if (!in) return Log(fmi2Error, "logStatusError", "cannot read " + manifest_path), false;
    manifest_ = ComponentManifest::FromJson(nlohmann::json::parse(in));
  } catch (const nlohmann::json::exception& e) {
    return Log(fmi2Error, "logStatusError", manifest_path + " is malformed: " + e.what()), false;
  }
  const std::string lib_path = resources + "/" + manifest_.library;
  library_ = dlopen(lib_path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!library_) return Log(fmi2Error, "logStatusError", "cannot load " + lib_path + ": " + dlerror()), false;
  std::string why;
  api_ = FindBlock(library_, host_, manifest_.component, &why);
  if (!api_) return Log(fmi2Error, "logStatusError", lib_path + ": " + why), false;
  u_.assign(static_cast<size_t>(manifest_.nu), 0.0);
  y_.assign(static_cast<size_t>(manifest_.ny), 0.0);
  for (const ExportedParameter& p : manifest_.parameters) values_.push_back(p.start);
  return true;
}

ExportedComponent::~ExportedComponent() {
  DropBlock();
  if (library_) dlclose(library_);
}

void ExportedComponent::HostLog(void* ctx, int32_t level, const char* message) {
  auto* c = static_cast<ExportedComponent*>(ctx);
  const fmi2Status s = level >= CICADA_LOG_ERROR ? fmi2Error : level == CICADA_LOG_WARNING ? fmi2Warning : fmi2OK;
  if (s != fmi2OK || c->logging_on_) c->Log(s, "logCicada", message ? message : "");
}

// Errors and warnings are always logged (an importer needs them to say what failed); the rest
// only with logging on.
void ExportedComponent::Log(fmi2Status status, const char* category, const std::string& message) {
  if (status == fmi2OK && !logging_on_) return;
  callbacks_->logger(callbacks_->componentEnvironment, name_.c_str(), status, category, "%s", message.c_str());
}

fmi2Status ExportedComponent::Refuse(const std::string& why, fmi2Status status) {
  Log(status, "logStatusError", why);
  return status;
}

fmi2Status ExportedComponent::Fail(cicada_status s, const char* call) {
  if (s == CICADA_OK) return fmi2OK;
  const std::string text = std::string(call) + " at t = " + Number(time_) + ": " + (block_ ? api_->last_error(block_) : "");
  if (s == CICADA_WARNING) return Log(fmi2Warning, "logStatusWarning", text), fmi2Warning;
  if (s == CICADA_DISCARD) return Log(fmi2Discard, "logStatusDiscard", text), fmi2Discard;
  state_ = State::failed;
  Log(s == CICADA_FATAL ? fmi2Fatal : fmi2Error, "logStatusError", text);
  return s == CICADA_FATAL ? fmi2Fatal : fmi2Error;
}

bool ExportedComponent::In(std::initializer_list<State> states, const char* call) {
  for (State s : states)
    if (state_ == s) return true;
  Log(fmi2Error, "logStatusError", std::string(call) + " is not allowed in this state (FMI 2.0 co-simulation call order)");
  return false;
}

}  // namespace cicada::fmi_export
