#include "tasks/checkpoint.hpp"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <unistd.h>

#include <boost/filesystem.hpp>

#include "cicada/numerics/optimization/seed.hpp"
#include "cicada/runtime/diagnostics.hpp"
#include "cicada/runtime/file_writing.hpp"

namespace cicada::runtime {

namespace fs = boost::filesystem;

namespace {

constexpr const char* kFormat = "cicada-checkpoint 2";  // 2: entries say what they stand for
constexpr const char* kManifest = "manifest.json";
constexpr const char* kEntrySuffix = ".entry";

// CICADA_TEST_KILL_AFTER: 0 = off.
long KillAfter() {
  static const long n = [] {
    const char* v = std::getenv("CICADA_TEST_KILL_AFTER");
    return v ? std::strtol(v, nullptr, 10) : 0L;
  }();
  return n;
}

std::atomic<long> g_saved{0};

// Writes path atomically: a temporary file beside it, flushed to disk, renamed over it, and the
// folder flushed so the rename itself survives a crash.
void WriteAtomically(const fs::path& path, const std::string& content) {
  const fs::path tmp = path.parent_path() / (path.filename().string() + ".tmp");
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  bool ok = fd >= 0;
  for (size_t at = 0; ok && at < content.size();) {
    const ssize_t n = ::write(fd, content.data() + at, content.size() - at);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    at += ok ? static_cast<size_t>(n) : 0;
  }
  ok = ok && ::fsync(fd) == 0;
  if (fd >= 0) ok = ::close(fd) == 0 && ok;
  ok = ok && std::rename(tmp.c_str(), path.c_str()) == 0;
  if (!ok) {
    const std::string why = FileErrorText(errno);
    ::unlink(tmp.c_str());
    throw RunError("cannot write checkpoint " + path.string() + ": " + why);
  }
  const int dir = ::open(path.parent_path().c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) ::fsync(dir), ::close(dir);
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path.string(), std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  if (!in) throw std::runtime_error("cannot read " + path.string());
  return ss.str();
}

// The first difference between two configs, as "a/b/c (was X, now Y)".
std::string FirstDifference(const Json& was, const Json& now) {
  const Json patch = Json::diff(was, now);
  if (patch.empty()) return "";
  const std::string path = patch[0].value("path", "");
  const Json::json_pointer p(path);
  auto show = [&](const Json& j) { return j.contains(p) ? j.at(p).dump() : std::string("absent"); };
  return (path.empty() ? "/" : path) + " (was " + show(was) + ", now " + show(now) + ")";
}

// "kind name" -> version for every component whose descriptor `d` is.
void AddComponent(Json& out, const Descriptor& d) { out[d.kind + " " + d.name] = d.version; }

// FNV-1a, 64 bits, as hex: names a config's candidate stream in every entry.
std::string StreamOf(const Json& identity) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : identity.dump()) h = (h ^ c) * 1099511628211ull;
  char b[20];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

// "method 'pso', run 3, seed 17" for messages.
std::string Said(const Json& s) {
  if (!s.is_object()) return "nothing it says";
  return "method '" + s.value("method", std::string("?")) + "', run " + (s.contains("run") ? s["run"].dump() : "?") +
         ", seed " + (s.contains("seed") ? s["seed"].dump() : "?");
}

void AddPlan(Json& out, const Plan& p) {
  for (const auto& b : p.blocks)
    if (b.factory) AddComponent(out, b.factory->descriptor);
}

}  // namespace

Json HexDouble(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%a", x);
  return b;
}

double FromHexDouble(const Json& j) {
  if (!j.is_string()) throw std::runtime_error("a checkpoint number is not hex-float text");
  const std::string s = j.get<std::string>();
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0') throw std::runtime_error("'" + s + "' is not a hex-float number");
  return x;
}

Json HexDoubles(const std::vector<double>& v) {
  Json a = Json::array();
  for (double x : v) a.push_back(HexDouble(x));
  return a;
}

std::vector<double> FromHexDoubles(const Json& j) {
  std::vector<double> v;
  for (const auto& e : j) v.push_back(FromHexDouble(e));
  return v;
}

namespace {
// best_signals' rows: [evaluations, best, [values]], the doubles exact.
Json ImprovementsJson(const std::vector<Improvement>& v) {
  Json a = Json::array();
  for (const Improvement& i : v) a.push_back({i.evaluations, HexDouble(i.best_fitness), HexDoubles(i.values)});
  return a;
}
}  // namespace

Json DriverResultJson(const DriverResult& r) {
  Json h = Json::array();
  for (const auto& [evals, best] : r.history) h.push_back({evals, HexDouble(best)});
  return {{"best_x", HexDoubles(r.best_x)}, {"best_fitness", HexDouble(r.best_fitness)},
          {"evaluations", r.evaluations}, {"diverged", r.diverged}, {"failed", r.failed},
          {"batches", r.batches}, {"history", h}, {"wall_seconds", HexDouble(r.wall_seconds)},
          {"report", r.report}, {"improvements", ImprovementsJson(r.improvements)}};
}

DriverResult DriverResultFromJson(const Json& j) {
  DriverResult r;
  r.best_x = FromHexDoubles(j.at("best_x"));
  r.best_fitness = FromHexDouble(j.at("best_fitness"));
  r.evaluations = j.at("evaluations").get<long>();
  r.diverged = j.at("diverged").get<long>();
  r.failed = j.at("failed").get<long>();
  r.batches = j.at("batches").get<long>();
  for (const auto& e : j.at("history")) r.history.emplace_back(e.at(0).get<long>(), FromHexDouble(e.at(1)));
  r.wall_seconds = FromHexDouble(j.at("wall_seconds"));
  r.report = j.at("report");
  for (const auto& e : j.value("improvements", Json::array()))
    r.improvements.push_back({e.at(0).get<long>(), FromHexDouble(e.at(1)), FromHexDoubles(e.at(2))});
  return r;
}

Json CheckpointIdentity(const Experiment& e) {
  Json config = e.plan.resolved;
  if (config.contains("task") && config["task"].is_object()) config["task"].erase("threads");
  Json components = Json::object();
  AddPlan(components, e.plan);
  const TaskSpec& t = e.task;
  if (t.optimizer) AddComponent(components, t.optimizer->descriptor);
  for (const auto& m : t.methods) {
    if (m.optimizer) AddComponent(components, m.optimizer->descriptor);
    if (m.graph.plan) AddPlan(components, *m.graph.plan);
  }
  for (const auto& b : t.baselines)
    if (b.graph.plan) AddPlan(components, *b.graph.plan);
  for (const auto& ev : t.also_evaluate) {
    for (const auto& g : ev.graphs)
      if (g.plan) AddPlan(components, *g.plan);
    for (const auto& b : ev.baselines)
      if (b.graph.plan) AddPlan(components, *b.graph.plan);
  }
  return {{"task", t.kind}, {"config", config}, {"components", components}};
}

std::string CheckpointFolder(const std::string& out_dir) {
  fs::path t = fs::absolute(out_dir).lexically_normal();
  if (t.filename() == "." || t.filename().empty()) t = t.parent_path();
  return (t.parent_path() / ("." + t.filename().string() + ".checkpoint")).string();
}

Checkpoint::Checkpoint(std::string folder, Json identity, bool resume, bool quiet)
    : folder_(std::move(folder)), identity_(std::move(identity)), stream_(StreamOf(identity_)), quiet_(quiet) {
  boost::system::error_code ec;
  const bool exists = fs::exists(folder_, ec);
  const bool has_manifest = exists && fs::exists(fs::path(folder_) / kManifest, ec);
  if (!resume || !has_manifest) {
    // Starting afresh: nothing of an earlier checkpoint may be mixed into this one.
    if (!quiet_ && !resume && exists)
      std::fprintf(stderr, "note: discarding the checkpoint of an interrupted run in %s (pass --resume to continue it)\n",
                   folder_.c_str());
    if (!quiet_ && resume)
      std::fprintf(stderr, "note: --resume: no checkpoint in %s; starting from the beginning\n", folder_.c_str());
    if (exists) fs::remove_all(folder_, ec);
    return;
  }
  try {
    Accept(Json::parse(ReadFile(fs::path(folder_) / kManifest)));
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception&) {  // unreadable, not JSON, or JSON of the wrong shape
    throw ConfigError({Diagnostic{folder_, 0, 0, "cannot resume: the checkpoint's manifest is unreadable; run "
                                                 "without --resume to start again"}});
  }
  LoadEntries();
  resumed_ = true;
  created_ = true;
}

// Refuses a checkpoint made by another format, task, config or component version.
void Checkpoint::Accept(const Json& manifest) {
  auto refuse = [&](const std::string& why) {
    throw ConfigError({Diagnostic{folder_, 0, 0, "cannot resume: " + why + "; run without --resume to start again"}});
  };
  if (!manifest.is_object() || manifest.value("format", "") != kFormat || !manifest.contains("identity"))
    refuse("the checkpoint was written by another cicada version (format '" +
           (manifest.is_object() ? manifest.value("format", "?") : std::string("?")) + "', this one reads '" + kFormat + "')");
  const Json& was = manifest["identity"];
  if (was.value("task", "") != identity_["task"].get<std::string>())
    refuse("the checkpoint belongs to a " + was.value("task", "?") + " task, this is a " +
           identity_["task"].get<std::string>() + " task");
  if (was.value("config", Json()) != identity_["config"])
    refuse("the checkpoint was made from another config: " + FirstDifference(was.value("config", Json()), identity_["config"]));
  std::string changed;
  const Json& wc = was.value("components", Json::object());
  for (auto it = identity_["components"].begin(); it != identity_["components"].end(); ++it) {
    const std::string then = wc.contains(it.key()) ? wc[it.key()].dump() : std::string("absent");
    if (then != it.value().dump())
      changed += (changed.empty() ? "" : ", ") + it.key() + " " + then + " then, " + it.value().dump() + " now";
  }
  if (!changed.empty()) refuse("the checkpoint was made with other component versions: " + changed);
}

void Checkpoint::LoadEntries() {
  for (const auto& de : fs::directory_iterator(folder_)) {
    const fs::path p = de.path();
    if (p.extension() != kEntrySuffix) continue;  // the manifest, a temporary file of a killed write
    std::string text;
    Entry e;
    try {
      text = ReadFile(p);
      const size_t nl = text.find('\n');
      e.meta = Json::parse(text.substr(0, nl));
      if (nl != std::string::npos) e.bytes = text.substr(nl + 1);
    } catch (const std::exception&) {
      throw ConfigError({Diagnostic{p.string(), 0, 0, "cannot resume: a checkpoint entry is unreadable; run without "
                                                      "--resume to start again"}});
    }
    const Json said = e.meta.is_object() ? e.meta.value("stands_for", Json()) : Json();
    if (!said.is_object() || said.value("stream", std::string()) != stream_)
      throw ConfigError({Diagnostic{p.string(), 0, 0, "cannot resume: this entry (" + Said(said) +
                                                      ") was written by another run into the same folder, from another "
                                                      "config or seed (its stream " + (said.is_object() ? said.value("stream", std::string("?")) : std::string("?")) +
                                                      ", this run's " + stream_ + "); run without --resume to start again"}});
    loaded_[p.stem().string()] = std::move(e);
  }
}

const Checkpoint::Entry* Checkpoint::Find(const std::string& name, const Json& stands_for) const {
  auto it = loaded_.find(name);
  if (it == loaded_.end()) return nullptr;
  Json said = it->second.meta.value("stands_for", Json::object());
  said.erase("stream");  // checked when loaded
  if (said != stands_for)
    throw ConfigError({Diagnostic{(fs::path(folder_) / (name + kEntrySuffix)).string(), 0, 0,
                                  "cannot resume: this entry stands for " + Said(said) + ", but this run's " + name +
                                      " is " + Said(stands_for) + "; run without --resume to start again"}});
  return &it->second;
}

void Checkpoint::Save(const std::string& name, const Json& stands_for, const Json& meta, const std::string& bytes) {
  Json stamped = meta;
  stamped["stands_for"] = stands_for;
  stamped["stands_for"]["stream"] = stream_;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!created_) {
      boost::system::error_code ec;
      fs::create_directories(folder_, ec);
      if (ec) throw RunError("cannot create checkpoint folder " + folder_ + ": " + FileErrorText(ec.value()));
      WriteAtomically(fs::path(folder_) / kManifest, Json{{"format", kFormat}, {"identity", identity_}}.dump(1) + "\n");
      created_ = true;
    }
    WriteAtomically(fs::path(folder_) / (name + kEntrySuffix), stamped.dump() + "\n" + bytes);
  }
  if (KillAfter() > 0 && ++g_saved == KillAfter()) std::raise(SIGKILL);
}

void Checkpoint::Remove() {
  boost::system::error_code ec;
  fs::remove_all(folder_, ec);
}

bool Checkpoint::TestHookActive() { return KillAfter() > 0; }

std::unique_ptr<Checkpoint> OpenCheckpoint(const Experiment& e, const std::string& out_dir, const RunOptions& ro) {
  if (e.task.kind != "tune" && e.task.kind != "compare") {
    if (ro.resume && !ro.quiet)
      std::fprintf(stderr, "note: --resume: a %s task is not checkpointed; it runs from the beginning\n",
                   e.task.kind.c_str());
    return nullptr;
  }
  return std::make_unique<Checkpoint>(CheckpointFolder(out_dir), CheckpointIdentity(e), ro.resume, ro.quiet);
}

Json TuneStandsFor(const TaskSpec& t) {
  return {{"method", t.optimizer ? t.optimizer->descriptor.name : std::string()}, {"run", 0}, {"seed", t.seed}};
}

Json CompareRunStandsFor(const TaskSpec& t, int k, int r) {
  return {{"method", t.methods[static_cast<size_t>(k)].name}, {"run", r},
          {"seed", numerics::DeriveSeed(t.seed, static_cast<uint64_t>(r))}};
}

std::optional<TuneState> LoadTuneState(const Checkpoint& c, const TaskSpec& t) {
  const Checkpoint::Entry* e = c.Find("tune", TuneStandsFor(t));
  if (!e) return std::nullopt;
  try {
    return TuneState{DriverResultFromJson(e->meta), e->bytes};
  } catch (const std::exception&) {
    throw ConfigError({Diagnostic{c.folder(), 0, 0, "cannot resume: the tune checkpoint is damaged; run without "
                                                    "--resume to start again"}});
  }
}

void SaveTuneState(Checkpoint& c, const TaskSpec& t, const TuneState& s, const Json& failures) {
  Json meta = DriverResultJson(s.progress);
  if (!failures.empty()) meta["failed_candidates"] = failures;  // without it, a resume forgot them
  c.Save("tune", TuneStandsFor(t), meta, s.optimizer_state);
}

Json LoadTuneFailures(const Checkpoint& c, const TaskSpec& t) {
  const Checkpoint::Entry* e = c.Find("tune", TuneStandsFor(t));
  return e && e->meta.contains("failed_candidates") ? e->meta["failed_candidates"] : Json::array();
}

}  // namespace cicada::runtime
