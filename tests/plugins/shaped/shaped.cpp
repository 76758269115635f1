// A plant whose shape comes from a file (ABI 1.5, block.h configured_descriptor), written against
// the raw C table: its ports, states and parameters are declared by the JSON file that its `file`
// parameter names (docs/writing-a-plugin.md, "Components shaped by their configuration"):
//   {"inputs": [{"name": "u", "unit": "K"}], "outputs": [{"name": "y", "depends_on": []}],
//    "states": 1, "parameters": [{"name": "k", "default": 2, "lo": 0, "hi": 5, "unit": "1/s"}],
//    "unavailable": {"label": "a String"}, "one_instance_per_process": false}
// Every state follows x' = -k x + u (k: the first file parameter, u: the first input, 0 without);
// every output is x[0] plus the inputs it lists in depends_on. Its `group` parameter names the
// group of the file's parameters, as an FMU plugin would.
#include <cicada/block.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace {

using Json = nlohmann::json;

const char* const kStatic = R"json({"kind": "plant", "name": "shaped", "version": "1.0",
  "summary": "a plant whose ports, states and parameters come from a .shape file (test of ABI 1.5)",
  "shape": "configured", "opens": [".shape"],
  "parameters": [
    {"name": "file", "type": "string", "mutability": "structural", "default": "", "doc": "the .shape file"},
    {"name": "group", "type": "string", "mutability": "structural", "default": "", "doc": "group of the file's parameters"}]})json";

enum class State { kCreated, kConfigured, kRunning };

struct Instance {
  State state = State::kCreated;
  std::string error, descriptor;
  int nu = 0, ny = 0, nx = 0;
  std::vector<std::vector<int>> feedthrough;  // per output: the inputs it adds
  std::vector<double> values;                 // the file's parameters
  double k() const { return values.empty() ? 0.0 : values[0]; }
};

Instance* I(cicada_block b) { return reinterpret_cast<Instance*>(b); }

cicada_status Fail(Instance* in, cicada_status s, const std::string& m) {
  in->error = m;
  return s;
}

const char* Describe() { return kStatic; }

cicada_status Create(const cicada_host_info*, void*, cicada_block* out) {
  *out = reinterpret_cast<cicada_block>(new Instance);
  return CICADA_OK;
}

void Destroy(cicada_block b) { delete I(b); }
const char* LastError(cicada_block b) { return I(b)->error.c_str(); }

Json ReadShape(const std::string& file) {
  std::ifstream f(file);
  if (!f) throw std::runtime_error("cannot read " + file);
  std::stringstream ss;
  ss << f.rdbuf();
  Json j = Json::parse(ss.str(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw std::runtime_error(file + " is not a JSON object");
  return j;
}

// The configured descriptor and sizes from the file; values from params where given.
void Shape(Instance* in, const Json& params) {
  const std::string file = params.value("file", "");
  if (file.empty()) throw std::runtime_error("parameter 'file' is empty");
  const Json s = ReadShape(file);
  const std::string group = params.value("group", "");
  Json d = Json::parse(kStatic);
  d.erase("shape");
  d.erase("opens");
  d["inputs"] = s.value("inputs", Json::array());
  d["outputs"] = s.value("outputs", Json::array());
  d["states"] = s.value("states", 0);
  in->nu = (int)d["inputs"].size(), in->ny = (int)d["outputs"].size(), in->nx = d["states"].get<int>();
  in->feedthrough.assign(in->ny, {});
  for (int o = 0; o < in->ny; ++o)
    for (const Json& name : d["outputs"][o].value("depends_on", Json::array()))
      for (int i = 0; i < in->nu; ++i)
        if (d["inputs"][i].value("name", "") == name) in->feedthrough[o].push_back(i);
  in->values.clear();
  for (const Json& p : s.value("parameters", Json::array())) {
    const std::string name = p.value("name", "");
    Json q = {{"name", name}, {"type", "real"}, {"mutability", "tunable"}, {"default", p.value("default", 0.0)},
              {"unit", p.value("unit", "")}};
    if (p.contains("lo")) q["min"] = p["lo"];
    if (p.contains("hi")) q["max"] = p["hi"];
    if (!group.empty()) q["group"] = group;
    d["parameters"].push_back(q);
    in->values.push_back(params.contains(name) ? params[name].get<double>() : p.value("default", 0.0));
  }
  if (s.contains("unavailable")) d["unavailable_ports"] = s["unavailable"];
  if (s.value("one_instance_per_process", false)) d["one_instance_per_process"] = true;
  in->descriptor = d.dump();
}

cicada_status Configure(cicada_block b, const char* params_json) {
  Instance* in = I(b);
  if (in->state != State::kCreated) return Fail(in, CICADA_ERROR, "call order: configure twice");
  try {
    Shape(in, Json::parse(params_json));
  } catch (const std::exception& e) {
    return Fail(in, CICADA_ERROR, e.what());
  }
  in->state = State::kConfigured;
  return CICADA_OK;
}

cicada_status SetParameters(cicada_block b, int32_t n, const int32_t* index, const double* value) {
  Instance* in = I(b);
  if (in->state != State::kConfigured) return Fail(in, CICADA_ERROR, "call order: set_parameters");
  for (int32_t i = 0; i < n; ++i) {
    const int slot = index[i] - 2;  // after file and group
    if (slot < 0 || slot >= (int)in->values.size()) return Fail(in, CICADA_ERROR, "no tunable slot " + std::to_string(index[i]));
    in->values[slot] = value[i];
  }
  return CICADA_OK;
}

cicada_status Init(cicada_block b, double, double* x0, int32_t nx) {
  Instance* in = I(b);
  if (in->state != State::kConfigured) return Fail(in, CICADA_ERROR, "call order: init");
  if (nx != in->nx) return Fail(in, CICADA_ERROR, "init: nx differs");
  for (int i = 0; i < nx; ++i) x0[i] = 0.0;
  in->state = State::kRunning;
  return CICADA_OK;
}

cicada_status Output(cicada_block b, double, const double* x, int32_t nx, const double* u, int32_t nu, double* y,
                     int32_t ny) {
  Instance* in = I(b);
  if (nx != in->nx || nu != in->nu || ny != in->ny) return Fail(in, CICADA_ERROR, "output: buffer lengths differ");
  for (int o = 0; o < ny; ++o) {
    y[o] = nx > 0 ? x[0] : 0.0;
    for (int i : in->feedthrough[o]) y[o] += u[i];
  }
  return CICADA_OK;
}

cicada_status Derivatives(cicada_block b, double, const double* x, int32_t nx, const double* u, int32_t nu,
                          double* xdot) {
  Instance* in = I(b);
  if (nx != in->nx || nu != in->nu) return Fail(in, CICADA_ERROR, "derivatives: buffer lengths differ");
  for (int i = 0; i < nx; ++i) xdot[i] = -in->k() * x[i] + (nu > 0 ? u[0] : 0.0);
  return CICADA_OK;
}

cicada_status Update(cicada_block, double, const double*, int32_t) { return CICADA_OK; }

cicada_status Reset(cicada_block b) {
  Instance* in = I(b);
  if (in->state != State::kCreated) in->state = State::kConfigured;
  return CICADA_OK;
}

const char* ConfiguredDescriptor(cicada_block b) {
  Instance* in = I(b);
  if (in->state == State::kCreated) {
    in->error = "call order: configured_descriptor before configure";
    return nullptr;
  }
  return in->descriptor.c_str();
}

cicada_block_api Table() {
  cicada_block_api api{};
  api.struct_size = sizeof(cicada_block_api);
  api.abi_version = CICADA_ABI_VERSION;
  api.name = "shaped";
  api.kind = CICADA_KIND_PLANT;
  api.describe = &Describe;
  api.create = &Create;
  api.destroy = &Destroy;
  api.last_error = &LastError;
  api.configure = &Configure;
  api.set_parameters = &SetParameters;
  api.init = &Init;
  api.output = &Output;
  api.derivatives = &Derivatives;
  api.update = &Update;
  api.reset = &Reset;
  api.configured_descriptor = &ConfiguredDescriptor;
  return api;
}

const cicada_block_api kTable = Table();
const cicada_block_api* const kBlocks[] = {&kTable};

}  // namespace

extern "C" CICADA_EXPORT cicada_status cicada_plugin_entry(const cicada_host_info* host, cicada_plugin_info* info) {
  const uint32_t v = cicada_abi_choose(host->abi_min_version, host->abi_version);
  if (v == 0 || CICADA_ABI_MINOR_OF(v) < 5) {  // an older host would wire the static descriptor: no ports
    if (CICADA_HAS_FIELD(info, cicada_plugin_info, message)) info->message = "shaped needs ABI 1.5 (configured_descriptor)";
    return CICADA_FATAL;
  }
  info->abi_version = v;
  info->plugin_name = "test_shaped";
  info->n_blocks = 1;
  info->n_optimizers = 0;
  info->blocks = kBlocks;
  return CICADA_OK;
}
