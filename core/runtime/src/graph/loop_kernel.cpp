#include "cicada/runtime/loop_kernel.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <boost/dll/shared_library.hpp>
#include <boost/filesystem.hpp>

#include "cicada/runtime/child_process.hpp"
#include "cicada/runtime/diagnostics.hpp"

// The compiler and flags that built cicada (core/runtime/CMakeLists.txt): a kernel is compiled
// as the generic loop was, so that their floating-point code agrees.
#ifndef CICADA_LOOP_KERNEL_CXX
#define CICADA_LOOP_KERNEL_CXX "c++"
#endif
#ifndef CICADA_LOOP_KERNEL_FLAGS
#define CICADA_LOOP_KERNEL_FLAGS "-O3 -DNDEBUG"
#endif

namespace cicada::runtime {

namespace fs = boost::filesystem;

struct LoopKernel::Library {
  boost::dll::shared_library lib;
};

LoopKernel::~LoopKernel() = default;

std::string LoopKernelId(const std::string& source) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : source) h = (h ^ c) * 1099511628211ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

namespace {

std::string Quoted(const std::string& s) {  // for sh: '...' with embedded quotes closed and escaped
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p.string(), std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::string LoopKernel::DefaultDir() {
  auto env = [](const char* name) {
    const char* v = std::getenv(name);
    return std::string(v ? v : "");
  };
  if (!env("CICADA_KERNEL_DIR").empty()) return env("CICADA_KERNEL_DIR");
  if (!env("XDG_CACHE_HOME").empty()) return (fs::path(env("XDG_CACHE_HOME")) / "cicada" / "loop-kernels").string();
  if (!env("HOME").empty()) return (fs::path(env("HOME")) / ".cache" / "cicada" / "loop-kernels").string();
  return (fs::temp_directory_path() / "cicada-loop-kernels").string();
}

std::shared_ptr<const LoopKernel> LoopKernel::Compile(const LoopKernelSpec& spec, const std::string& dir) {
  if (spec.source.empty()) throw RunError("loop kernel: nothing to compile: " + spec.why);
  boost::system::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw RunError("loop kernel: cannot create folder " + dir + ": " + ec.message());
  // The library's name carries the compile command's hash too: another compiler or other flags
  // build their own copy.
  const char* cxx = std::getenv("CICADA_CXX");
  const std::string compile = std::string(cxx && *cxx ? cxx : CICADA_LOOP_KERNEL_CXX) + " " + CICADA_LOOP_KERNEL_FLAGS +
                              " -std=c++17 -fPIC -shared -fvisibility=hidden";
  const std::string stem = "cicada_loop_" + spec.id + "_" + LoopKernelId(compile).substr(0, 8);
  const fs::path so = fs::path(dir) / (stem + ".so");
  if (!fs::exists(so)) {
    // Source and library are written under temporary names and renamed when complete, so
    // concurrent processes and interrupted builds never leave a half-written file behind.
    const std::string tag = ".partial-" + std::to_string(::getpid());
    const fs::path src = fs::path(dir) / (stem + ".cpp");
    const fs::path src_tmp = fs::path(dir) / (stem + tag + ".cpp");
    const fs::path so_tmp = fs::path(dir) / (stem + tag + ".so");
    const fs::path log = fs::path(dir) / (stem + tag + ".log");
    {
      std::ofstream out(src_tmp.string(), std::ios::binary);
      out << spec.source;
      if (!out) throw RunError("loop kernel: cannot write " + src_tmp.string());
    }
    fs::rename(src_tmp, src, ec);
    const std::string command = compile + " -o " + Quoted(so_tmp.string()) + " " + Quoted(src.string()) + " > " +
                                Quoted(log.string()) + " 2>&1";
    // Through RunChild, not system(): system() ignores SIGINT while the compiler runs, so a
    // Ctrl-C during a first-use compile was lost. The shell is there for the redirection and the
    // flags, which come as one string; RunChild's stop reaches the shell's whole process group.
    ChildResult rc;
    try {
      rc = RunChild({"/bin/sh", "-c", command}, dir);
    } catch (...) {  // interrupted: no half-built library, no log left behind
      fs::remove(so_tmp, ec);
      fs::remove(log, ec);
      throw;
    }
    const std::string output = ReadAll(log);
    fs::remove(log, ec);
    if (!rc.started || rc.exit_code != 0) {
      fs::remove(so_tmp, ec);
      throw RunError("loop kernel: the compiler failed (" + command + "):\n" + (rc.started ? output : rc.error));
    }
    fs::rename(so_tmp, so, ec);
    if (ec) throw RunError("loop kernel: cannot move the library to " + so.string() + ": " + ec.message());
  }
  std::shared_ptr<LoopKernel> k(new LoopKernel());
  k->lib_ = std::make_unique<Library>();
  try {
    k->lib_->lib.load(so, boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local);
  } catch (const std::exception& e) {
    throw RunError("loop kernel: cannot load " + so.string() + ": " + e.what());
  }
  auto& lib = k->lib_->lib;
  for (const char* sym : {"cicada_loop_kernel_abi", "cicada_loop_kernel_args_size", "cicada_loop_kernel_id",
                          "cicada_loop_kernel_run_plain", "cicada_loop_kernel_run_sums"})
    if (!lib.has(sym)) throw RunError("loop kernel: " + so.string() + " has no symbol " + sym);
  const int abi = lib.get<int()>("cicada_loop_kernel_abi")();
  if (abi != kLoopKernelAbi)
    throw RunError("loop kernel: " + so.string() + " has interface version " + std::to_string(abi) + ", this cicada " +
                   std::to_string(kLoopKernelAbi));
  // The generated source repeats cicada_loop_kernel_args: a layout that drifted is caught here.
  const int args_size = lib.get<int()>("cicada_loop_kernel_args_size")();
  if (args_size != static_cast<int>(sizeof(cicada_loop_kernel_args)))
    throw RunError("loop kernel: " + so.string() + " passes arguments of " + std::to_string(args_size) +
                   " bytes, this cicada " + std::to_string(sizeof(cicada_loop_kernel_args)));
  const std::string id = lib.get<const char*()>("cicada_loop_kernel_id")();
  if (id != spec.id) throw RunError("loop kernel: " + so.string() + " is kernel " + id + ", not " + spec.id);
  k->run_plain_ = lib.get<int(cicada_loop_kernel_args*)>("cicada_loop_kernel_run_plain");
  k->run_sums_ = lib.get<int(cicada_loop_kernel_args*)>("cicada_loop_kernel_run_sums");
  k->id_ = spec.id;
  k->ref_ = spec.ref;
  k->out_ = spec.out;
  k->path_ = so.string();
  k->source_ = spec.source;
  return k;
}

}  // namespace cicada::runtime
