// Temporary-file-and-rename output, with signal-time cleanup of pending temporaries.
#include "output/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace tpde {
namespace {

constexpr int kMaxPending = 16;
// Fixed storage the signal handler can read without allocating.
char g_pending[kMaxPending][4096];
std::atomic<bool> g_used[kMaxPending];
std::mutex g_mutex;

extern "C" void on_signal(int sig) {
  for (int i = 0; i < kMaxPending; ++i)
    if (g_used[i].load()) unlink(g_pending[i]);
  const char msg[] = "tpde-cl: interrupted; no output written\n";
  ssize_t ignored = write(2, msg, sizeof msg - 1);
  (void)ignored;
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

}  // namespace

void install_interrupt_cleanup() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

void write_atomically(const std::string& path, const std::function<void(std::ostream&)>& fill) {
  namespace fs = std::filesystem;
  fs::path target(path);
  std::error_code ec;
  if (fs::is_directory(target, ec)) throw std::runtime_error(path + ": is a directory");
  std::string tmp = (target.parent_path() / ("." + target.filename().string() + ".tmp-" +
                                             std::to_string(getpid()))).string();
  int slot = reserve(tmp);
  try {
    {
      std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
      if (!f) throw std::runtime_error(path + ": cannot write (" + std::strerror(errno) + ")");
      fill(f);
      f.flush();
      if (!f) throw std::runtime_error(path + ": write failed (" + std::strerror(errno) + ")");
    }
    fs::rename(tmp, target, ec);
    if (ec) throw std::runtime_error(path + ": cannot rename into place (" + ec.message() + ")");
  } catch (...) {
    std::remove(tmp.c_str());
    release(slot);
    throw;
  }
  release(slot);
}

}  // namespace tpde
