#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/atomic_file.h"
#include "cubist/error.h"

namespace cubist {

namespace {

// The temporary name that is visible while a file is being put in place, so that a signal
// handler of the program's (remove_pending_output) can remove it. One at a time suffices:
// outputs are written one after another.
char pending_path[4096];
std::atomic<bool> pending{false};

[[noreturn]] void fail(const std::string& path, const std::string& what, int error) {
  throw InputError("cannot write " + path + ": " + what + ": " + std::strerror(error));
}

// A hidden name in `folder` no file has yet, short whatever the output is called (so that a
// name near the file system's limit still works): .cubist-XXXXXX.
std::string temporary_name(const std::filesystem::path& folder, unsigned attempt) {
  static std::atomic<unsigned> counter{0};
  const unsigned long value = static_cast<unsigned long>(getpid()) * 2654435761u + counter++ + attempt * 7919u;
  char name[32];
  std::snprintf(name, sizeof name, ".cubist-%06lx", value & 0xffffff);
  return (folder / name).string();
}

void set_pending(const std::string& temp) {
  if (temp.size() >= sizeof(pending_path)) return;  // not removable by a handler; still removed on error
  std::memcpy(pending_path, temp.c_str(), temp.size() + 1);
  pending.store(true);
}

// An unnamed file in `folder` (O_TMPFILE: nothing is visible until it is linked, so a SIGKILL
// or a full disk leaves nothing behind), or -1 where the file system cannot make one.
int open_unnamed(const std::filesystem::path& folder, mode_t mode) {
#ifdef O_TMPFILE
  return ::open(folder.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, mode);
#else
  (void)folder;
  (void)mode;
  errno = EOPNOTSUPP;
  return -1;
#endif
}

// Gives the unnamed file `fd` the name `path`: linked straight there when nothing has the name
// (one atomic step), else linked under a temporary name and renamed over the old file.
void link_into_place(int fd, const std::string& path, const std::filesystem::path& folder) {
  const std::string self = "/proc/self/fd/" + std::to_string(fd);
  if (::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, path.c_str(), AT_SYMLINK_FOLLOW) == 0) return;
  if (errno != EEXIST) fail(path, "cannot link the new file", errno);
  for (unsigned attempt = 0;; ++attempt) {
    const std::string temp = temporary_name(folder, attempt);
    if (::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, temp.c_str(), AT_SYMLINK_FOLLOW) != 0) {
      if (errno == EEXIST && attempt < 100) continue;
      fail(path, "cannot link the new file", errno);
    }
    set_pending(temp);
    if (std::rename(temp.c_str(), path.c_str()) != 0) {
      const int error = errno;
      unlink(temp.c_str());
      pending.store(false);
      fail(path, "rename failed", error);
    }
    pending.store(false);
    return;
  }
}

// Where O_TMPFILE is missing: a named temporary file, removed on every way out this process sees.
int create_named(const std::filesystem::path& folder, const std::string& path, std::string& temp, mode_t mode) {
  for (unsigned attempt = 0;; ++attempt) {
    temp = temporary_name(folder, attempt);
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
    if (fd >= 0) {
      set_pending(temp);
      return fd;
    }
    if (errno != EEXIST || attempt >= 100) fail(path, "cannot create a temporary file in " + folder.string(), errno);
  }
}

}  // namespace

void remove_pending_output() {
  if (pending.load()) unlink(pending_path);
}

void write_file_atomically(const std::string& path, const std::string& contents) {
  write_file_atomically(path, [&](const ContentSink& sink) { sink(contents); });
}

void write_file_atomically(const std::string& path, const std::function<void(const ContentSink&)>& produce) {
  const std::filesystem::path target(path);
  const std::filesystem::path folder =
      target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  const mode_t mask = umask(0);  // the permissions a normally created file gets
  umask(mask);
  const mode_t mode = 0666 & ~mask;
  std::string temp;  // empty while the file has no name
  int fd = open_unnamed(folder, mode);
  if (fd < 0) {
    if (errno != EOPNOTSUPP && errno != EISDIR && errno != EINVAL && errno != ENOENT)
      fail(path, "cannot create a file in " + folder.string(), errno);
    fd = create_named(folder, path, temp, mode);
  }
  // Closes the descriptor and removes the named temporary file, if any, keeping errno.
  bool discarded = false;
  const auto discard = [&] {
    if (discarded) return;
    discarded = true;
    const int error = errno;
    close(fd);
    if (!temp.empty()) unlink(temp.c_str());
    pending.store(false);
    errno = error;
  };
  const ContentSink sink = [&](std::string_view piece) {
    size_t written = 0;
    while (written < piece.size()) {
      const ssize_t n = ::write(fd, piece.data() + written, piece.size() - written);
      if (n < 0) {
        if (errno == EINTR) continue;
        discard();
        // EFBIG: the file size limit (ulimit -f); the program ignores SIGXFSZ to get it.
        fail(path, errno == EFBIG ? "the file size limit (ulimit -f) is reached" : "write failed", errno);
      }
      written += static_cast<size_t>(n);
    }
  };
  try {
    produce(sink);
  } catch (...) {
    discard();  // once: the sink may have already
    throw;
  }
  if (fsync(fd) != 0) {
    discard();
    fail(path, "fsync failed", errno);
  }
  if (temp.empty()) {
    try {
      link_into_place(fd, path, folder);
    } catch (...) {
      close(fd);
      throw;
    }
    close(fd);
    return;
  }
  if (fchmod(fd, mode) != 0 || close(fd) != 0) {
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
