// The cicada CLI as a child process the test can signal: started with posix_spawn (no shell in
// between, so a signal reaches cicada itself), waited for with a bounded timeout.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace test {

struct Child {
  pid_t pid = -1;
  int status = 0;
  bool exited = false;
  int exit_code() const { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }
};

// Kills and reaps a child the test did not wait for (a failed REQUIRE leaves no process behind).
struct ChildGuard {
  Child& c;
  ~ChildGuard() {
    if (c.pid > 0 && !c.exited && ::waitpid(c.pid, &c.status, WNOHANG) == 0) {
      ::kill(c.pid, SIGKILL);
      ::waitpid(c.pid, &c.status, 0);
    }
  }
};

// Starts cicada with args, in folder cwd, with extra "NAME=value" environment entries (they
// replace inherited ones of the same name), stdout and stderr to log.
inline Child StartCli(const std::vector<std::string>& args, const std::string& cwd, const std::string& log,
                      const std::vector<std::string>& env = {}) {
  std::vector<std::string> e = env;
  e.push_back(std::string("CICADA_PLUGIN_PATH=") + CICADA_TEST_PLUGIN_DIR);
  for (char** v = environ; *v; ++v) {
    std::string s = *v, name = s.substr(0, s.find('='));
    bool replaced = false;
    for (auto& x : e) replaced |= x.compare(0, name.size() + 1, name + "=") == 0;
    if (!replaced) e.push_back(s);
  }
  std::vector<std::string> a = {CICADA_CLI};
  a.insert(a.end(), args.begin(), args.end());
  std::vector<char*> argv, envp;
  for (auto& s : a) argv.push_back(const_cast<char*>(s.c_str()));
  for (auto& s : e) envp.push_back(const_cast<char*>(s.c_str()));
  argv.push_back(nullptr);
  envp.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addchdir_np(&fa, cwd.c_str());
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  Child c;
  if (posix_spawn(&c.pid, CICADA_CLI, &fa, nullptr, argv.data(), envp.data()) != 0) c.pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return c;
}

// Polls until done() or the deadline; true if done() came true. A bounded wait for a condition,
// not a sleep that orders events.
inline bool WaitFor(const std::function<bool()>& done, double seconds = 60) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

// Waits for the child to end (at most `seconds`; then kills it, exited stays false).
inline void WaitChild(Child& c, double seconds = 60) {
  c.exited = WaitFor([&] { return ::waitpid(c.pid, &c.status, WNOHANG) == c.pid; }, seconds);
  if (!c.exited) {
    ::kill(c.pid, SIGKILL);
    ::waitpid(c.pid, &c.status, 0);
  }
}

}  // namespace test

namespace test {

struct Finished {
  int status = -1;     // exit code (-1: killed by a signal or timed out)
  std::string output;  // stdout and stderr together
};

inline std::string ReadText(const std::string& path) {
  std::string s;
  if (FILE* f = std::fopen(path.c_str(), "rb")) {
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
    std::fclose(f);
  }
  return s;
}

// Runs cicada to the end in folder cwd.
inline Finished RunCli(const std::vector<std::string>& args, const std::string& cwd,
                       const std::vector<std::string>& env = {}) {
  static int count = 0;
  const std::string log = "/tmp/cicada-test-" + std::to_string(::getpid()) + "-cli-" + std::to_string(++count) + ".log";
  Child c = StartCli(args, cwd, log, env);
  Finished f;
  if (c.pid < 0) return f;
  WaitChild(c);
  f.status = c.exit_code();
  f.output = ReadText(log);
  std::remove(log.c_str());
  return f;
}

}  // namespace test
