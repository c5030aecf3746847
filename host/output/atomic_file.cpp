// Output batches: temporaries, the all-at-once commit, write-through to devices, signal cleanup.
#include "output/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>

namespace tpde {
namespace {

constexpr int kMaxPending = 16;
// Fixed storage the signal handler can read without allocating.
char g_pending[kMaxPending][4096];
std::atomic<bool> g_used[kMaxPending];
std::mutex g_mutex;
std::atomic<bool> g_committing{false};
std::atomic<int> g_deferred{0};  // a signal that arrived during the renames
std::atomic<unsigned> g_sequence{0};
// Whether stderr is a terminal, where a progress line may be open without its newline: the
// interrupt's message then starts a line of its own (isatty is not safe in the handler).
std::atomic<bool> g_tty{false};
// The solve whose rounds a first SIGINT ends (interrupt_stops_rounds); lock-free, so the handler may read it.
std::atomic<Monitor*> g_rounds{nullptr};
static_assert(std::atomic<Monitor*>::is_always_lock_free && std::atomic<uint64_t>::is_always_lock_free &&
              std::atomic<bool>::is_always_lock_free);

void say(const char* msg) {
  if (g_tty.load()) {
    const ssize_t ignored = write(2, "\n", 1);
    (void)ignored;
  }
  const ssize_t ignored = write(2, msg, std::strlen(msg));
  (void)ignored;
}

extern "C" void on_signal(int sig) {
  if (g_committing.load()) {  // renames under way: let them finish (commit() exits after them)
    g_deferred.store(sig);
    return;
  }
  if (Monitor* m = g_rounds.load(); sig == SIGINT && m && m->rounds_done.load() > 0 && !m->stop_rounds.exchange(true)) {
    say("tpde-cl: interrupted: ending the rounds after the one under way, then writing the result "
        "(interrupt again to stop at once, writing nothing)\n");
    return;
  }
  for (int i = 0; i < kMaxPending; ++i)
    if (g_used[i].load()) unlink(g_pending[i]);
  say("tpde-cl: interrupted; no output written\n");
  _exit(128 + sig);
}

int reserve(const std::string& tmp) {
  std::lock_guard<std::mutex> lock(g_mutex);
  for (int i = 0; i < kMaxPending; ++i)
    if (!g_used[i].load() && tmp.size() < sizeof g_pending[i]) {
      std::memcpy(g_pending[i], tmp.c_str(), tmp.size() + 1);
      g_used[i].store(true);
      return i;
    }
  return -1;
}

void release(int slot) {
  if (slot >= 0) g_used[slot].store(false);
}

std::string io_error(const std::string& path, const char* what) {
  return path + ": " + what + " (" + std::strerror(errno) + ")";
}

// Runs `fill` into `stream`, then checks that everything reached the file.
void fill_stream(const std::string& path, std::ofstream& f, const std::function<void(std::ostream&)>& fill) {
  if (!f) throw std::runtime_error(io_error(path, "cannot write"));
  fill(f);
  f.flush();
  if (!f) throw std::runtime_error(io_error(path, "write failed"));
  f.close();
  if (f.fail()) throw std::runtime_error(io_error(path, "write failed"));
}

// A fresh temporary beside `target`: a short name (a target's name may already be NAME_MAX long),
// created exclusively so that concurrent runs never share one.
std::string make_temporary(const std::filesystem::path& target, int* slot) {
  const std::filesystem::path dir = target.parent_path();
  for (;;) {
    const std::string tmp =
        (dir / (".tpde-" + std::to_string(getpid()) + "-" + std::to_string(g_sequence.fetch_add(1)) + ".tmp")).string();
    *slot = reserve(tmp);  // registered before it exists: an interrupt cannot leave it behind
    const int fd = open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      close(fd);
      return tmp;
    }
    const int err = errno;
    release(*slot);
    *slot = -1;
    if (err != EEXIST) {
      errno = err;
      throw std::runtime_error(io_error(target.string(), "cannot create a temporary file beside it"));
    }
  }
}

}  // namespace

void install_interrupt_cleanup() {
  g_tty.store(isatty(2) != 0);
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

void interrupt_stops_rounds(Monitor* m) { g_rounds.store(m); }

OutputBatch::~OutputBatch() {
  for (const Pending& p : pending_) {
    if (!p.tmp.empty()) std::remove(p.tmp.c_str());
    release(p.slot);
  }
}

void OutputBatch::add(const std::string& path, std::function<void(std::ostream&)> fill) {
  struct stat st;
  if (stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) throw std::runtime_error(path + ": is a directory");
    if (!S_ISREG(st.st_mode)) {  // a device or a pipe: nothing to keep, nothing to rename onto
      pending_.push_back(Pending{path, "", std::move(fill), -1});
      return;
    }
  }
  Pending p{path, "", nullptr, -1};
  p.tmp = make_temporary(std::filesystem::path(path), &p.slot);
  pending_.push_back(p);  // from here on, the destructor removes the temporary
  std::ofstream f(p.tmp, std::ios::binary | std::ios::trunc);
  fill_stream(path, f, fill);
}

void OutputBatch::commit() {
  for (Pending& p : pending_)
    if (p.tmp.empty()) {
      std::ofstream f(p.path, std::ios::binary);
      fill_stream(p.path, f, p.fill);
      p.fill = nullptr;
    }
  g_committing.store(true);
  std::string failed;
  for (Pending& p : pending_) {
    if (p.tmp.empty()) continue;
    if (failed.empty() && std::rename(p.tmp.c_str(), p.path.c_str()) != 0)
      failed = io_error(p.path, "cannot rename into place");
    else if (failed.empty())
      p.tmp.clear();
  }
  g_committing.store(false);
  if (const int sig = g_deferred.load()) {
    for (const Pending& p : pending_)
      if (!p.tmp.empty()) unlink(p.tmp.c_str());
    say(failed.empty() ? "tpde-cl: interrupted after the outputs were written\n" : "tpde-cl: interrupted\n");
    _exit(128 + sig);
  }
  if (!failed.empty()) throw std::runtime_error(failed);  // the destructor removes what is left
}

void write_atomically(const std::string& path, const std::function<void(std::ostream&)>& fill) {
  OutputBatch batch;
  batch.add(path, fill);
  batch.commit();
}

}  // namespace tpde
