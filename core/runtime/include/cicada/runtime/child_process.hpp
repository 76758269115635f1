// Runs a helper program (gnuplot) as a child process, without a shell and without system(),
// which would ignore SIGINT in cicada while the child runs. A stop request (interrupt.hpp) is
// forwarded to the child, and Interrupted is thrown once it has ended.
#pragma once

#include <string>
#include <vector>

namespace cicada::runtime {

struct ChildResult {
  bool started = false;  // false: the program was not found or could not be started
  int exit_code = -1;    // when it exited normally
  int signal = 0;        // when a signal ended it
  std::string error;     // why it did not start
};

// argv[0] is looked up in PATH; the child runs in folder cwd, its output to /dev/null.
// Throws Interrupted if a stop was requested while it ran.
ChildResult RunChild(const std::vector<std::string>& argv, const std::string& cwd);

}  // namespace cicada::runtime
