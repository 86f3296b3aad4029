#include "sweep/slurm_submit.hpp"

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

extern char** environ;

namespace hilemu::sweep {
namespace {

// A pipe's two ends, closed when it goes out of scope.
class Pipe {
 public:
  Pipe() {
    if (::pipe2(ends_.data(), O_CLOEXEC) != 0)
      throw SlurmError(std::string("cannot make a pipe: ") + std::strerror(errno));
  }
  ~Pipe() {
    close_read();
    close_write();
  }
  Pipe(const Pipe&) = delete;
  Pipe& operator=(const Pipe&) = delete;
  int read_end() const { return ends_[0]; }
  int write_end() const { return ends_[1]; }
  void close_read() { close_end(0); }
  void close_write() { close_end(1); }

 private:
  void close_end(int which) {
    if (ends_[which] >= 0) ::close(ends_[which]);
    ends_[which] = -1;
  }
  std::array<int, 2> ends_{-1, -1};
};

class FileActions {
 public:
  FileActions() { posix_spawn_file_actions_init(&actions_); }
  ~FileActions() { posix_spawn_file_actions_destroy(&actions_); }
  FileActions(const FileActions&) = delete;
  FileActions& operator=(const FileActions&) = delete;
  posix_spawn_file_actions_t* get() { return &actions_; }

 private:
  posix_spawn_file_actions_t actions_;
};

std::string trimmed(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.pop_back();
  return text;
}

// The exit status as a shell reports it: 128 + N for a child killed by signal N.
int exit_status_of(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return 255;
}

}  // namespace

SlurmSubmission submit_and_wait(const std::filesystem::path& script,
                                const std::function<void(const std::string& job_id)>& submitted,
                                const std::string& sbatch) {
  std::vector<std::string> words = {sbatch, "--parsable", "--wait", script.string()};
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  argv.push_back(nullptr);

  Pipe out;
  Pipe err;
  FileActions actions;
  posix_spawn_file_actions_addopen(actions.get(), STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(actions.get(), out.write_end(), STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(actions.get(), err.write_end(), STDERR_FILENO);
  pid_t child = -1;
  const int spawned = posix_spawnp(&child, sbatch.c_str(), actions.get(), nullptr, argv.data(), environ);
  if (spawned == ENOENT) {
    throw SlurmError(sbatch + " not found" + (sbatch.find('/') == std::string::npos ? " on PATH" : "") +
                     ": --submit needs Slurm's client commands (Debian: slurm-client) on a machine of the cluster;"
                     " without --submit, hilemu sweep slurm only writes the script");
  }
  if (spawned != 0) throw SlurmError("cannot start " + sbatch + ": " + std::strerror(spawned));
  out.close_write();
  err.close_write();

  std::string standard_output;
  std::string standard_error;
  std::string job_id;
  std::array<pollfd, 2> sources = {pollfd{out.read_end(), POLLIN, 0}, pollfd{err.read_end(), POLLIN, 0}};
  std::array<std::string*, 2> sinks = {&standard_output, &standard_error};
  int open_sources = 2;
  while (open_sources > 0) {
    if (::poll(sources.data(), sources.size(), -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (std::size_t i = 0; i < sources.size(); ++i) {
      if (sources[i].fd < 0 || sources[i].revents == 0) continue;
      std::array<char, 4096> buffer{};
      const ssize_t count = ::read(sources[i].fd, buffer.data(), buffer.size());
      if (count < 0 && errno == EINTR) continue;
      if (count <= 0) {
        sources[i].fd = -1;  // poll ignores a negative descriptor; the Pipe closes it
        --open_sources;
        continue;
      }
      sinks[i]->append(buffer.data(), static_cast<std::size_t>(count));
    }
    // --parsable prints the id alone on a line as soon as the job is queued, long before --wait ends.
    if (job_id.empty()) {
      if (const auto end = standard_output.find('\n'); end != std::string::npos) {
        job_id = trimmed(standard_output.substr(0, end));
        if (!job_id.empty() && submitted) submitted(job_id);
      }
    }
  }
  int wait_status = 0;
  while (::waitpid(child, &wait_status, 0) < 0) {
    if (errno != EINTR) throw SlurmError(std::string("waiting for sbatch: ") + std::strerror(errno));
  }
  const int status = exit_status_of(wait_status);
  if (job_id.empty()) {
    job_id = trimmed(standard_output);  // an id without its line end
    if (!job_id.empty() && submitted) submitted(job_id);
  }
  if (job_id.empty()) {
    const std::string said = trimmed(standard_error);
    throw SlurmError(sbatch + " refused " + script.string() + " (exit status " + std::to_string(status) + ")" +
                     (said.empty() ? std::string(", and said nothing") : ":\n" + said));
  }
  return SlurmSubmission{job_id, status, trimmed(standard_error)};
}

}  // namespace hilemu::sweep
