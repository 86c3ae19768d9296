/// The files around a run, without HDF5 (POSIX): which file a path names (device and inode), a fresh
/// temporary name next to a target, whether a target may be created or replaced, and work done in a
/// child process, so that a crash or a library left broken by a failed write cannot reach the caller.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <limits.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace chute {

/// A file's identity: device and inode; empty for no file.
struct FileId {
  dev_t dev = 0;
  ino_t ino = 0;
  explicit operator bool() const { return dev != 0 || ino != 0; }
  bool operator==(const FileId& o) const { return dev == o.dev && ino == o.ino; }
  bool operator!=(const FileId& o) const { return !(*this == o); }
};

namespace files {

/// The file `path` names (through symbolic links), or {} if there is none.
inline FileId file_id(const std::string& path) {
  struct stat st {};
  return !path.empty() && ::stat(path.c_str(), &st) == 0 ? FileId{st.st_dev, st.st_ino} : FileId{};
}

/// The entry `path` names itself (a link, not what it points to), or {} if there is none.
inline FileId entry_id(const std::string& path) {
  struct stat st {};
  return !path.empty() && ::lstat(path.c_str(), &st) == 0 ? FileId{st.st_dev, st.st_ino} : FileId{};
}

/// The folder of `path` ("." for a bare name).
inline std::string folder_of(const std::string& path) {
  const std::filesystem::path p(path);
  return p.has_parent_path() ? p.parent_path().string() : ".";
}

inline std::string name_of(const std::string& path) { return std::filesystem::path(path).filename().string(); }

/// Whether a and b name the same file: by identity where one exists; a file still to be made by the
/// identity of its folder and its name. Paths that cannot be resolved (too long, a missing folder, a
/// dangling link) never name the same file.
inline bool same_file(const std::string& a, const std::string& b) {
  const FileId ia = file_id(a), ib = file_id(b);
  if (ia || ib) return ia == ib;
  const auto new_name = [](const std::string& p) {
    struct stat st {};
    return !name_of(p).empty() && ::lstat(p.c_str(), &st) != 0 && errno == ENOENT;
  };
  if (!new_name(a) || !new_name(b) || name_of(a) != name_of(b)) return false;
  const FileId fa = file_id(folder_of(a));
  return fa && fa == file_id(folder_of(b));
}

/// Most bytes in a name in `folder` (NAME_MAX of its file system).
inline std::size_t name_max(const std::string& folder) {
  const long n = ::pathconf(folder.c_str(), _PC_NAME_MAX);
  return n > 0 ? std::size_t(n) : std::size_t(NAME_MAX);
}

/// A fresh name next to `path`: its name, ".tmp-" and 8 random letters and digits, the name cut (at a
/// UTF-8 character boundary) so that the whole fits NAME_MAX and PATH_MAX. Not predictable, so no
/// one can have planted a file or a link there.
inline std::string temporary_name(const std::string& path) {
  static constexpr char symbols[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
  std::random_device random;
  std::string suffix = ".tmp-";
  for (int i = 0; i < 8; ++i) suffix += symbols[random() % (sizeof symbols - 1)];
  std::string name = name_of(path);
  const std::size_t folder_part = path.size() - name.size(), fixed = folder_part + suffix.size();
  const std::size_t room = std::min(name_max(folder_of(path)) - suffix.size(),
                                    fixed < std::size_t(PATH_MAX) ? std::size_t(PATH_MAX) - 1 - fixed : 0);
  if (name.size() > room) {
    std::size_t cut = room;
    while (cut > 0 && (static_cast<unsigned char>(name[cut]) & 0xC0) == 0x80) --cut;  // not inside a character
    name.resize(cut);
  }
  return path.substr(0, folder_part) + name + suffix;
}

inline const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISLNK(mode)) return "a symbolic link";
  return "not a regular file";
}

/// Why `path` cannot be what the name of a file to be written may be, or "": a new name in a folder
/// the user may write, or a regular file (not a link) the user may write. With `probe`, a file with the
/// temporary name the writer will use is also created and removed (NAME_MAX, PATH_MAX, a read-only
/// or full file system: all found before a run rather than after it).
inline std::string why_not_writable(const std::string& path, bool probe) {
  if (path.empty()) return "the file name is empty";
  const std::string name = name_of(path), folder = folder_of(path);
  if (name.empty() || name == "." || name == "..") return "the name is a folder's, not a file's";
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode))
      return std::string("it is ") + kind_of(st.st_mode) +
             ", not a regular file (allowed: a new file, or a regular "
             "file to replace)";
    if (::access(path.c_str(), W_OK) != 0 || (st.st_mode & (S_IWUSR | S_IWGRP | S_IWOTH)) == 0)
      return "it is read-only";
  } else if (errno == ENAMETOOLONG) {
    const std::size_t most = name_max(folder);
    if (name.size() > most)
      return "its name is " + std::to_string(name.size()) + " bytes long: allowed at most " + std::to_string(most);
    return "the path is " + std::to_string(path.size()) + " bytes long: allowed at most " +
           std::to_string(PATH_MAX - 1);
  } else if (errno != ENOENT && errno != ENOTDIR) {
    return std::strerror(errno);
  }
  struct stat dir {};
  if (::stat(folder.c_str(), &dir) != 0) return "folder '" + folder + "' does not exist";
  if (!S_ISDIR(dir.st_mode)) return "'" + folder + "' is not a folder";
  if (::access(folder.c_str(), W_OK | X_OK) != 0) return "folder '" + folder + "' is not writable";
  for (int attempt = 0; probe && attempt < 100; ++attempt) {
    const std::string tmp = temporary_name(path);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (fd >= 0) {
      ::close(fd);
      ::unlink(tmp.c_str());
      return "";
    }
    if (errno != EEXIST) return "cannot create a file in folder '" + folder + "': " + std::strerror(errno);
  }
  return "";
}

/// Removes `path` if it is the regular file `id` (never a link's target, never another file).
inline void remove_own(const std::string& path, FileId id) {
  struct stat st {};
  if (id && ::lstat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && id == FileId{st.st_dev, st.st_ino})
    ::unlink(path.c_str());
}

/// Makes a rename in `folder` durable (best effort).
inline void sync_folder(const std::string& folder) {
  if (const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); fd >= 0) ::fsync(fd), ::close(fd);
}

/// Writes all of text to fd (a pipe).
inline void send(int fd, const std::string& text) {
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    done += std::size_t(n);
  }
}

constexpr int crash_signals[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};

/// How work done in a child process ended.
struct ChildOutcome {
  bool ran = false;        // false: no child could be made, the work was not done
  std::string text;        // what the child sent
  int signal = 0;          // the signal that ended the child, or 0
  bool timed_out = false;  // killed after `seconds`
};

/// Runs work(fd) in a child process that reports through fd (a pipe) and ends with _exit: no atexit
/// handlers (HDF5's teardown), no crash handlers (Python's faulthandler), no core file; every signal
/// but a crash's held (a stop request is for the parent), SIGXFSZ ignored (a file size limit is an EFBIG error), and
/// killed with its parent, or after `seconds` if that is > 0.
inline ChildOutcome in_child(const std::function<void(int)>& work, double seconds = 0) {
  int fds[2];
  if (::pipe(fds) != 0) return {};
  ::fcntl(fds[0], F_SETFD, FD_CLOEXEC);
  sigset_t held, before;  // the child starts with every signal held but those of a crash
  sigfillset(&held);
  for (int sig : crash_signals) sigdelset(&held, sig);
  ::pthread_sigmask(SIG_SETMASK, &held, &before);
  const pid_t parent = ::getpid(), pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
#ifdef __linux__
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(1);
#endif
    const rlimit no_core{0, 0};
    ::setrlimit(RLIMIT_CORE, &no_core);
    for (int sig : crash_signals) std::signal(sig, SIG_DFL);
    std::signal(SIGXFSZ, SIG_IGN);
    if (const int null = ::open("/dev/null", O_WRONLY); null >= 0) ::dup2(null, STDERR_FILENO), ::close(null);
    work(fds[1]);
    ::_exit(0);
  }
  ::pthread_sigmask(SIG_SETMASK, &before, nullptr);
  ::close(fds[1]);
  if (pid < 0) {
    ::close(fds[0]);
    return {};
  }
  ChildOutcome out;
  out.ran = true;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
#ifdef F_SETPIPE_SZ
  ::fcntl(fds[0], F_SETPIPE_SZ, 1 << 20);  // a result of many MB crosses in fewer turns of the two processes
#endif
  std::vector<char> buf(std::size_t(1) << 16);
  for (;;) {  // until the child closes the pipe (it ended), or the deadline
    if (seconds > 0) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) {
        out.timed_out = true;
        ::kill(pid, SIGKILL);
        break;
      }
      pollfd p{fds[0], POLLIN, 0};
      if (::poll(&p, 1, int(std::min<long long>(left.count(), 1000))) <= 0) continue;
    }
    const ssize_t n = ::read(fds[0], buf.data(), buf.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    out.text.append(buf.data(), std::size_t(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status)) out.signal = WTERMSIG(status);
  return out;
}

}  // namespace files
}  // namespace chute
