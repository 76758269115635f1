// The one rule for relative paths in a config: every parameter that names a file or folder (a
// descriptor's "path", an opener's `file`), task.data, a baseline's config and plugin_paths is
// taken from the config file's folder; a config that is not a file (a dict from Python, the
// simulate-plant command's) has the working directory instead. docs/decisions.md says why.
#pragma once

#include <string>
#include <vector>

#include "cicada/runtime/descriptor.hpp"
#include "cicada/runtime/diagnostics.hpp"
#include "cicada/runtime/json_document.hpp"

namespace cicada::runtime {

// The folder relative paths in `doc` are taken from: the config file's ("" for a document named
// "<...>": the working directory).
std::string ConfigFolder(const JsonDocument& doc);

// `value` made absolute against `folder` ("" = the working directory) and normalised. "" with
// `why` set ("WHAT: no file /abs/path (relative to the config's folder)", WHAT e.g. "parameter
// 'file'" or "task.data") when no file (kind "file") or folder (kind "folder") is there.
std::string ResolvePath(const std::string& value, const std::string& kind, const std::string& folder,
                        const std::string& what, std::string& why);

// Every path parameter of `d` in the resolved `params` (non-empty, not one of its path_words)
// made absolute against the config's folder; a missing one is an error at its pointer under
// `ptr`, prefixed with `who` ("component 'ref' (table_source): ").
void ResolvePathParameters(const JsonDocument& doc, const std::string& ptr, const std::string& who,
                           const Descriptor& d, Json& params, std::vector<Diagnostic>& errors);

}  // namespace cicada::runtime
