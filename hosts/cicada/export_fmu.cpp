#include "export_fmu.hpp"

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <random>

#include "cicada/fmi/archive_write.hpp"
#include "cicada/fmi/fmu_error.hpp"
#include "cicada/runtime/diagnostics.hpp"
#include "cicada/runtime/experiment.hpp"
#include "fmu_export_shape.hpp"
#include "fmu_model_description.hpp"
#include "tuned_parameters.hpp"

namespace cicada::host {

namespace fs = std::filesystem;
using runtime::ConfigError;

namespace {

// A fresh random (version 4) UUID: each export is a new FMU.
std::string FreshGuid() {
  std::random_device rd;
  unsigned char b[16];
  for (unsigned char& c : b) c = static_cast<unsigned char>(rd() & 0xFF);
  b[6] = static_cast<unsigned char>((b[6] & 0x0F) | 0x40);
  b[8] = static_cast<unsigned char>((b[8] & 0x3F) | 0x80);
  char s[40];
  std::snprintf(s, sizeof s, "{%02x%02x%02x%02x-%02x%02x-%02x%02x-%02x%02x-%02x%02x%02x%02x%02x%02x}", b[0], b[1], b[2], b[3],
                b[4], b[5], b[6], b[7], b[8], b[9], b[10], b[11], b[12], b[13], b[14], b[15]);
  return s;
}

// The component's instance name as a C identifier (the binary's name and the FMI functions' prefix).
std::string ModelIdentifier(const std::string& component) {
  std::string id;
  for (char c : component) id += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  if (id.empty() || std::isdigit(static_cast<unsigned char>(id[0]))) id = "cicada_" + id;
  return id;
}

// The FMU binary, built beside the plugins: <exe>/../lib/cicada/fmu-export/.
std::string ShimPath() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path shim = exe.parent_path().parent_path() / "lib" / "cicada" / "fmu-export" / "cicada_fmu_shim.so";
  if (ec || !fs::exists(shim, ec))
    throw runtime::RunError("the FMU binary " + shim.string() + " is missing: this cicada was built without it");
  return shim.string();
}

void CheckOut(const std::string& out) {
  const fs::path p(out);
  const fs::path folder = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw ConfigError("--out " + out + ": the folder " + folder.string() + " does not exist");
  if (fs::is_directory(p, ec)) throw ConfigError("--out " + out + ": is a folder, not an .fmu file to write");
}

// The component named in the config file itself, before --from's overrides are applied to it.
void CheckComponentNamed(const ExportFmuOptions& o) {
  const runtime::Json root = runtime::JsonDocument::Load(o.config).root();
  std::vector<std::string> names;
  if (root.contains("components") && root["components"].is_object())
    for (auto& [name, c] : root["components"].items()) {
      if (name == o.component) return;
      names.push_back(name);
    }
  throw ConfigError(o.config + ": no component '" + o.component + "'" + runtime::NearestHint(o.component, names));
}

const runtime::PlannedBlock& FindComponent(const runtime::Experiment& e, const ExportFmuOptions& o) {
  for (const runtime::PlannedBlock& b : e.plan.blocks)
    if (b.name == o.component) return b;
  throw ConfigError(o.config + ": no component '" + o.component + "' in the experiment's graph");
}

}  // namespace

ExportedFmu ExportFmu(const ExportFmuOptions& o, runtime::PluginRegistry& registry) {
  CheckOut(o.out);
  CheckComponentNamed(o);
  runtime::RunOptions ro;
  ro.quiet = true;
  ExportedFmu done;
  if (!o.from.empty()) {
    TunedParameters t = TunedParametersOf(o.from, o.component);
    done.from = t.source;
    ro.overrides = t.overrides;
  }
  const runtime::Experiment e = runtime::LoadExperiment(o.config, ro, registry);
  if (e.task.kind == "fit") throw ConfigError(o.config + ": a fit task has no components to export");
  FmuExportShape s = ExportShape(e.plan, FindComponent(e, o));
  const std::string shim = ShimPath();
  done.model_identifier = ModelIdentifier(o.component);
  s.manifest.guid = FreshGuid();
  s.manifest.library = fs::path(s.library).filename().string();
  std::vector<fmi::ArchiveEntry> entries = {
      {"modelDescription.xml", "", ModelDescriptionXml(s, done.model_identifier, "cicada export-fmu")},
      {"binaries/linux64/" + done.model_identifier + ".so", shim, ""},
      {"resources/" + s.manifest.library, s.library, ""},
      {"resources/" + std::string(fmi_export::kManifestName), "", s.manifest.ToJson().dump(2) + "\n"}};
  try {
    fmi::WriteArchive(o.out, entries);
  } catch (const fmi::FmuError& err) {
    throw ConfigError(err.what());
  }
  done.type = s.type;
  done.inputs = static_cast<int>(s.inputs.size());
  done.outputs = static_cast<int>(s.outputs.size());
  done.parameters = static_cast<int>(s.manifest.parameters.size());
  done.step = s.manifest.sample_time;
  return done;
}

}  // namespace cicada::host
