// What produced a run: the cicada version and build commit, the compiler, and every plugin
// library the experiment uses (its file, plugin name, ABI version, components with their versions,
// SHA-256). Written into metrics.json, config.resolved.json and the foot of comparison*.md, so that
// two runs whose code differs are told apart without guessing (docs/results.md, "Provenance").
#pragma once

#include <string>

#include "cicada/runtime/experiment.hpp"

namespace cicada::runtime {

// {"cicada_version", "build_commit", "compiler": {"id", "version"}}: this build's.
Json BuildProvenance();

// BuildProvenance() with "plugins": the libraries of the components and optimizers that the
// experiment's graphs and task use (not every library found on the plugin path), sorted by file.
// A library that cannot be read now has "sha256": null and "sha256_error".
Json RunProvenance(const Experiment& e);

// The markdown foot of a table: the same, one line per library.
std::string ProvenanceMarkdown(const Json& provenance);

}  // namespace cicada::runtime
