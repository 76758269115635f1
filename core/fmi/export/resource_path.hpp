// fmuResourceLocation (a file URI, FMI 2.0 section 2.1.5) as a local folder path.
#pragma once

#include <string>

namespace cicada::fmi_export {

// "file:///a/b%20c/" and "file:/a/b%20c" -> "/a/b c"; "file://localhost/a" -> "/a"; "" for
// anything that is not a local file URI.
std::string ResourcePath(const std::string& uri);

}  // namespace cicada::fmi_export
