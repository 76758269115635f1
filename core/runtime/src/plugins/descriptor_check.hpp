// Private: what the loader checks in a plugin's component tables and descriptors before it
// registers anything, so that a broken library is skipped at load (naming the fault) instead
// of crashing or failing every command later (docs/writing-a-plugin.md, "What the loader checks").
#pragma once

#include <string>

#include <cicada/block.h>
#include <cicada/optimizer.h>

#include "cicada/runtime/descriptor.hpp"

namespace cicada::runtime {

// Each throws std::runtime_error with one line naming the component and its first fault.
// The table: present, long enough, the entries the host calls set, describe() answering.
void CheckBlockTable(const cicada_block_api* api, int index);
void CheckOptimizerTable(const cicada_optimizer_api* api, int index);
// The descriptor: a type name, port, slot and parameter names present and unique, bounds in
// order, defaults within them.
void CheckDescriptor(const Descriptor& d, const char* table_name);

}  // namespace cicada::runtime
