// save_state / load_state for the optimizer plugins that adapt a numerics kernel through a
// BatchLedger (pso, cpso, ga): the state is a tag line, the ledger line, then the kernel's own
// state (cicada/numerics/io/state_io.hpp), all text in the "C" locale, doubles as hex floats.
#pragma once

#include <locale>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include <cicada/batch_ledger.hpp>
#include <cicada/component.hpp>
#include <cicada/numerics/io/state_io.hpp>

namespace cicada_plugins {

// Refuses (cicada::Discard: nothing written, retry later) while asked candidates are untold.
template <class Kernel>
std::string SaveKernelState(const char* tag, const cicada::BatchLedger& ledger, const std::optional<Kernel>& kernel) {
  if (!kernel) throw std::logic_error("save_state: not initialised");
  if (ledger.outstanding() > 0)
    throw cicada::Discard("save_state: " + std::to_string(ledger.outstanding()) +
                          " asked candidates are not told yet");
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os << tag << '\n';
  ledger.Save(os);
  cicada::numerics::StateWriter w(os);
  kernel->SaveState(w);
  return os.str();
}

// Loads into copies and commits only when everything was read, so a refused state changes nothing.
template <class Kernel>
void LoadKernelState(const char* tag, const std::string& bytes, cicada::BatchLedger& ledger, std::optional<Kernel>& kernel) {
  if (!kernel) throw std::logic_error("load_state: not initialised");
  std::istringstream is(bytes);
  is.imbue(std::locale::classic());
  cicada::numerics::StateReader r(is);
  r.Tag(tag);
  cicada::BatchLedger l;
  l.Load(is);
  Kernel k = *kernel;
  k.LoadState(r);
  std::string rest;
  if (is >> rest) throw std::invalid_argument("load_state: unexpected data after the state");
  kernel = std::move(k);
  ledger = std::move(l);
}

}  // namespace cicada_plugins
