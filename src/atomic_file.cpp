#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <string>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "atomic_file.h"
#include "cubist/error.h"

namespace cubist {

namespace {
// The temporary file being written, so that an interrupt can remove it. One at a time suffices:
// outputs are written one after another.
char pending_path[4096];
std::atomic<bool> pending{false};

extern "C" void remove_pending_and_exit(int signal_number) {
  if (pending.load()) unlink(pending_path);
  std::signal(signal_number, SIG_DFL);
  std::raise(signal_number);
}

// A signal the process inherited as ignored (nohup's SIGHUP, a shell's background SIGINT) stays
// ignored: replacing it would let the signal kill a run the user meant to survive it.
void install_handlers_once() {
  static const bool installed = [] {
    for (int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) {
      struct sigaction current {};
      if (sigaction(s, nullptr, &current) == 0 && current.sa_handler == SIG_IGN) continue;
      std::signal(s, remove_pending_and_exit);
    }
    return true;
  }();
  (void)installed;
}

[[noreturn]] void fail(const std::string& path, const std::string& what, int error) {
  throw InputError("cannot write " + path + ": " + what + ": " + std::strerror(error));
}
}  // namespace

void write_file_atomically(const std::string& path, const std::string& contents) {
  write_file_atomically(path, [&](const ContentSink& sink) { sink(contents); });
}

void write_file_atomically(const std::string& path, const std::function<void(const ContentSink&)>& produce) {
  install_handlers_once();
  const std::filesystem::path target(path);
  const std::filesystem::path folder =
      target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  // Built by appending: GCC 12 warns falsely (-Wrestrict, its bug 105329) on "." + string.
  std::string hidden_name(1, '.');
  hidden_name.append(target.filename().string()).append(".XXXXXX");
  std::string temp = (folder / hidden_name).string();
  if (temp.size() >= sizeof(pending_path)) throw InputError("output path too long: " + path);
  const int fd = mkstemp(temp.data());
  if (fd < 0) fail(path, "cannot create a temporary file in " + folder.string(), errno);
  std::memcpy(pending_path, temp.c_str(), temp.size() + 1);
  pending.store(true);
  bool abandoned = false;
  auto abandon = [&](const char* what) {
    const int error = errno;
    abandoned = true;
    close(fd);
    unlink(temp.c_str());
    pending.store(false);
    fail(path, what, error);
  };
  const ContentSink sink = [&](std::string_view piece) {
    size_t written = 0;
    while (written < piece.size()) {
      const ssize_t n = ::write(fd, piece.data() + written, piece.size() - written);
      if (n < 0) {
        if (errno == EINTR) continue;
        abandon("write failed");
      }
      written += static_cast<size_t>(n);
    }
  };
  try {
    produce(sink);
  } catch (...) {
    if (!abandoned) {  // a throw of the producer's own
      close(fd);
      unlink(temp.c_str());
      pending.store(false);
    }
    throw;
  }
  // mkstemp makes the file private; give it the permissions a normally created file gets.
  const mode_t mask = umask(0);
  umask(mask);
  if (fchmod(fd, 0666 & ~mask) != 0) abandon("chmod failed");
  if (fsync(fd) != 0) abandon("fsync failed");
  if (close(fd) != 0) {
    const int error = errno;
    unlink(temp.c_str());
    pending.store(false);
    fail(path, "close failed", error);
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    const int error = errno;
    unlink(temp.c_str());
    pending.store(false);
    fail(path, "rename failed", error);
  }
  pending.store(false);
}

}  // namespace cubist
