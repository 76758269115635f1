// Loop kernels: the simulator's major-step loop generated as C++ for one graph's program,
// compiled to a shared library and run instead of the generic loop (the idea of Simulink's
// accelerator mode). The kernel calls the same blocks through the same C tables with the same
// arguments, in the same order, and does the same divergence test and tracking sums: results are
// bit for bit those of the generic loop. What it saves is the generic loop's interpretation of
// its program (loops over ops, pointers to arguments and copies, safe ranges read from tables):
// offsets and limits become constants. docs/loop-kernels.md says when a graph qualifies and what
// it measured.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace cicada::runtime {

// The runtime <-> kernel interface (C layout). The generated source repeats this struct; a kernel
// reports kLoopKernelAbi and the struct's size, so one built against another layout is refused.
extern "C" {
struct cicada_loop_kernel_args {
  double* signals;                 // GraphInstance's signal vector
  double* inputs;                  // its input buffers (blocks that do not read in place)
  double* states;                  // its continuous states (empty: kernels need none)
  void* const* handles;            // the block handles the kernel calls, in its own order
  void* const* functions;          // the C-table entries it calls, in its own order
  double t0, dt;
  long steps;
  double sae, ise;                 // the fused tracking sums, in and out (run_sums only)
  long n;
  long k;                          // out: the step it stopped at (-1: before the first)
  int32_t block;                   // out: the block whose call failed
  int32_t status;                  // out: that call's status
  void* host;                      // for check
  // The divergence test flagged step k: the host names what diverged. Nonzero stops the run
  // (a false alarm, an overflow of finite values in the finiteness sum, returns 0).
  int32_t (*check)(void* host, long k, double t);
};
}
constexpr int kLoopKernelAbi = 1;

// What GraphInstance::LoopKernelFor generates: the kernel's source and its identity.
struct LoopKernelSpec {
  std::string source;  // empty when the program is outside what kernels cover
  std::string why;     // why not, then
  std::string id;      // hash of the source: a kernel is used only by a program that generates it
  int ref = -1, out = -1;  // the fused tracking pair baked in (signal offsets), or -1
};

// A compiled, loaded kernel. Shared by every GraphInstance of the same plan (one per worker).
class LoopKernel {
 public:
  // Compiles spec.source into dir (created if missing) as cicada_loop_<id>_<command hash>.so, or
  // loads it from there when that library is already present. The compiler is $CICADA_CXX, else
  // the one that built cicada, with cicada's optimisation flags. Throws RunError with the
  // compiler's output when it fails; a half-built library never takes the final name.
  static std::shared_ptr<const LoopKernel> Compile(const LoopKernelSpec& spec, const std::string& dir);
  // Where runs keep their kernels: $CICADA_KERNEL_DIR, else $XDG_CACHE_HOME/cicada/loop-kernels,
  // else ~/.cache/cicada/loop-kernels, else the temporary folder's cicada-loop-kernels.
  static std::string DefaultDir();
  ~LoopKernel();

  const std::string& id() const { return id_; }
  int ref() const { return ref_; }
  int out() const { return out_; }
  const std::string& path() const { return path_; }
  const std::string& source() const { return source_; }  // the C++ it was compiled from
  // 0: completed; 1: diverged (check said stop); 2: a block's call failed (block, status).
  int Run(cicada_loop_kernel_args* args, bool sums) const { return (sums ? run_sums_ : run_plain_)(args); }

 private:
  LoopKernel() = default;
  struct Library;
  std::unique_ptr<Library> lib_;
  std::string id_, path_, source_;
  int ref_ = -1, out_ = -1;
  int (*run_plain_)(cicada_loop_kernel_args*) = nullptr;
  int (*run_sums_)(cicada_loop_kernel_args*) = nullptr;
};

// 64-bit FNV-1a of the text, as 16 hex digits: a kernel's id.
std::string LoopKernelId(const std::string& source);

}  // namespace cicada::runtime
