// A source y = t + level that crashes the process on purpose: a segfault, an abort or a hang
// inside an evaluation (when its tunable level is above `above`, from time `at` on), a
// std::bad_alloc thrown there (an allocation that failed), an abort in
// its destructor, or an abort when its library is unloaded after any instance ran. For the
// isolation mode and the commit order (docs/experiments.md, "Plugins that crash or hang").
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <string>

#include <unistd.h>

#include <cicada/plugin.hpp>

namespace {

// Set by an instance of mode "abort_at_unload"; the library's static destructor then aborts,
// as a plugin whose global state was corrupted would at dlclose or exit.
bool armed_for_unload = false;
struct AbortAtUnload {
  ~AbortAtUnload() {
    if (armed_for_unload) std::abort();
  }
} abort_at_unload;

}  // namespace

class Crash : public cicada::Trajectory {
 public:
  static constexpr const char* kName = "test_crash";
  static void Declare(cicada::Spec<Crash>& s) {
    s.Summary("crashes the process on purpose (test block)");
    s.String("mode", &Crash::mode_, "none")
        .Choices({"none", "segfault", "abort", "hang", "bad_alloc", "abort_in_destroy", "abort_at_unload"});
    s.Real("at", &Crash::at_, 0.0).Doc("time from which it misbehaves");
    s.Real("above", &Crash::above_, 0.0).Bounds(-100, 100).Doc("it misbehaves when level > above");
    s.Real("level", &Crash::level_, 0.0).Bounds(-100, 100).Tunable("crash");
    s.Output("y");
  }
  ~Crash() override {
    if (mode_ == "abort_in_destroy" && ran_) std::abort();
  }
  void DoInit(double, double*) override {
    ran_ = true;
    if (mode_ == "abort_at_unload") armed_for_unload = true;
  }
  void DoOutput(double t, const double*, const double*, double* y) override {
    y[0] = t + level_;
    if (t < at_ || level_ <= above_) return;
    if (mode_ == "segfault") {
      // A write to an unmapped page, past a sanitizer's handler, so that the process dies of the
      // signal in every build (address 16: not null, which UBSan would report itself).
      std::signal(SIGSEGV, SIG_DFL);
      volatile char* volatile page = reinterpret_cast<volatile char*>(uintptr_t{16});
      *page = 1;
    }
    if (mode_ == "abort") std::abort();
    if (mode_ == "bad_alloc") throw std::bad_alloc();
    if (mode_ == "hang")
      for (;;) ::pause();  // forever: only a kill ends it
  }

 private:
  std::string mode_ = "none";
  double at_ = 0, above_ = 0, level_ = 0;
  bool ran_ = false;
};

CICADA_PLUGIN("test_crash", Crash)
