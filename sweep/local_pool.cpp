#include "sweep/local_pool.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>

#include "sweep/case_runner.hpp"
#include "sweep/sweep_file.hpp"

extern char** environ;

namespace hilemu::sweep {

namespace {

volatile sig_atomic_t stop_requested = 0;

void request_stop(int) { stop_requested = 1; }

// Installs the stop handler for the pool's lifetime (no SA_RESTART: waitpid returns EINTR) and
// puts the previous ones back.
class StopSignals {
 public:
  StopSignals() {
    stop_requested = 0;
    struct sigaction action {};
    action.sa_handler = request_stop;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_interrupt_);
    sigaction(SIGTERM, &action, &previous_terminate_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &previous_interrupt_, nullptr);
    sigaction(SIGTERM, &previous_terminate_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction previous_interrupt_ {};
  struct sigaction previous_terminate_ {};
};

std::filesystem::path own_executable() {
  std::error_code error;
  const std::filesystem::path path = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) throw SweepError("hilemu sweep run: error: cannot find its own executable: " + error.message());
  return path;
}

pid_t start_case(const std::filesystem::path& executable, const PoolOptions& options, std::size_t index) {
  const std::string file = options.sweep_file.string();
  const std::string out = options.out.string();
  const std::string number = std::to_string(index);
  std::vector<std::string> words{executable.string(), "sweep", "case", file, "--index", number, "--out", out};
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  // The case's log.txt holds what it has to say; the pool's own terminal stays for the progress.
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  posix_spawnattr_setsigdefault(&attributes, &defaults);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  pid_t child = 0;
  const int status = posix_spawn(&child, argv[0], &actions, &attributes, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  if (status != 0)
    throw SweepError("hilemu sweep run: error: cannot start a case: " + std::string{std::strerror(status)});
  return child;
}

std::string clock_text(double seconds) {
  const long long whole = std::llround(seconds);
  char text[32];
  std::snprintf(text, sizeof text, "%lld:%02lld:%02lld", whole / 3600, whole / 60 % 60, whole % 60);
  return text;
}

void draw(std::ostream& stream, std::size_t done, std::size_t total, double elapsed) {
  constexpr int width = 30;
  const double fraction = total ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
  const int filled = static_cast<int>(fraction * width);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(width, '.');
  std::string eta = "--:--:--";
  if (done > 0) eta = clock_text(elapsed / static_cast<double>(done) * static_cast<double>(total - done));
  stream << "\r[" << bar << "] " << done << "/" << total << " " << static_cast<int>(fraction * 100.0) << "%  elapsed "
         << clock_text(elapsed) << "  ETA " << eta << "   " << std::flush;
}

}  // namespace

bool case_finished(const std::filesystem::path& out, std::size_t index) {
  std::ifstream stream(result_file(out, index));
  if (!stream) return false;
  std::ostringstream text;
  text << stream.rdbuf();
  const std::string content = text.str();
  return content.find("\"status\": \"ok\"") != std::string::npos ||
         content.find("\"status\": \"failed\"") != std::string::npos;
}

PoolOutcome run_pool(const PoolOptions& options, const std::vector<std::size_t>& indices, std::ostream& progress) {
  PoolOutcome outcome;
  std::vector<std::size_t> pending;
  for (std::size_t index : indices) {
    if (case_finished(options.out, index)) {
      ++outcome.skipped;
    } else {
      pending.push_back(index);
    }
  }
  unsigned jobs = options.jobs;
  if (jobs == 0) jobs = static_cast<unsigned>(std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN)));
  const std::filesystem::path executable = own_executable();
  const StopSignals signals;
  const auto started = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  };
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  if (options.progress) draw(progress, 0, pending.size(), 0.0);
  while (next < pending.size() || !running.empty()) {
    while (!stop_requested && running.size() < jobs && next < pending.size()) {
      const std::size_t index = pending[next++];
      running.emplace(start_case(executable, options, index), index);
    }
    if (stop_requested) {
      for (const auto& [child, index] : running) ::kill(child, SIGTERM);
    }
    int status = 0;
    const pid_t child = ::waitpid(-1, &status, 0);
    if (child < 0) {
      if (errno == EINTR) continue;
      break;  // ECHILD: nothing left
    }
    const auto found = running.find(child);
    if (found == running.end()) continue;
    running.erase(found);
    if (stop_requested) continue;  // a case stopped halfway counts as not run
    ++outcome.finished;
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 2;
    if (code == 1) ++outcome.failed;
    if (code != 0 && code != 1) ++outcome.errors;
    if (options.progress) draw(progress, outcome.finished, pending.size(), elapsed());
  }
  if (options.progress) progress << "\n";
  outcome.interrupted = stop_requested != 0;
  return outcome;
}

}  // namespace hilemu::sweep
