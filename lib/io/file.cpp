// The output writer of lib/io/file.hpp. POSIX only (open/rename/flock/link), as the rest of the
// file handling.
#include "io/file.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <pthread.h>

#include "core/error.hpp"

namespace prt {
namespace {

std::string errno_text(int e) { return std::strerror(e); }

std::string dirname_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string join(const std::string& dir, const std::string& name) {
  if (dir.empty()) return name;
  return dir.back() == '/' ? dir + name : dir + "/" + name;
}

// ---------------------------------------------------------------------------------------------
// The registry of live temporaries: fixed slots, so that a signal handler can walk it without
// allocating or locking (std::atomic<int> is lock-free).
// ---------------------------------------------------------------------------------------------

constexpr int kSlots = 64;
constexpr size_t kSlotPath = 4096;
struct Slot {
  std::atomic<int> state{0};  // 0 free, 1 being filled, 2 live
  char path[kSlotPath];
};
Slot g_slots[kSlots];

// The slot of `path`, or -1 when every slot is taken or the path is too long (that temporary is
// then left to a later run's stale-temporary cleanup).
int register_temporary(const std::string& path) {
  if (path.size() >= kSlotPath) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_slots[i].state.compare_exchange_strong(expected, 1)) {
      std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
      g_slots[i].state.store(2);
      return i;
    }
  }
  return -1;
}

void unregister_temporary(int slot) {
  if (slot >= 0) g_slots[slot].state.store(0);
}

std::string temporary_name(const std::string& target) {
  static std::atomic<unsigned long> sequence{0};
  return target + ".prt-tmp." + std::to_string(long(getpid())) + "." + std::to_string(sequence.fetch_add(1));
}

// A test hook (tests/test_outputs.cpp): PRT_TEST_RAISE_DURING_WRITE=SIGNUM raises that signal
// once, right after the first bytes of a replaced file reach its temporary.
int raise_during_write() {
  static const int sig = [] {
    const char* s = std::getenv("PRT_TEST_RAISE_DURING_WRITE");
    return s ? std::atoi(s) : 0;
  }();
  return sig;
}

// ---------------------------------------------------------------------------------------------
// Sinks over descriptors
// ---------------------------------------------------------------------------------------------

class FdSink final : public Sink {
 public:
  // seekable: fd is a regular file this sink has written from its start (a temporary).
  FdSink(int fd, std::string name, bool hook, bool seekable = false)
      : fd_(fd), name_(std::move(name)), hook_(hook), seekable_(seekable) {}
  bool seekable() const override { return seekable_; }

 protected:
  void emit(const char* data, size_t n) override {
    while (n > 0) {
      const ssize_t w = ::write(fd_, data, n);
      if (w < 0) {
        if (errno == EINTR) continue;
        fail(PRT_ERROR_IO, name_ + ": cannot write: " + errno_text(errno));
      }
      if (w == 0) fail(PRT_ERROR_IO, name_ + ": cannot write: no bytes accepted");
      data += w;
      n -= size_t(w);
    }
    if (hook_ && raise_during_write()) {
      hook_ = false;
      std::raise(raise_during_write());
    }
  }
  void overwrite(uint64_t offset, const char* data, size_t n) override {
    if (!seekable_) Sink::overwrite(offset, data, n);
    while (n > 0) {
      const ssize_t w = ::pwrite(fd_, data, n, off_t(offset));
      if (w < 0) {
        if (errno == EINTR) continue;
        fail(PRT_ERROR_IO, name_ + ": cannot write: " + errno_text(errno));
      }
      if (w == 0) fail(PRT_ERROR_IO, name_ + ": cannot write: no bytes accepted");
      data += w, offset += uint64_t(w), n -= size_t(w);
    }
  }

 private:
  int fd_;
  std::string name_;
  bool hook_;
  bool seekable_;
};

bool is_own_descriptor_path(const std::string& p, int* fd) {
  auto number = [](const char* s, int* out) {
    if (!*s) return false;
    long v = 0;
    for (const char* c = s; *c; ++c) {
      if (*c < '0' || *c > '9' || v > 1000000) return false;
      v = v * 10 + (*c - '0');
    }
    *out = int(v);
    return true;
  };
  if (p == "/dev/stdout") return *fd = 1, true;
  if (p == "/dev/stderr") return *fd = 2, true;
  if (p.rfind("/dev/fd/", 0) == 0) return number(p.c_str() + 8, fd);
  for (const std::string& self : {std::string("/proc/self/fd/"), std::string("/proc/thread-self/fd/"),
                                 "/proc/" + std::to_string(long(getpid())) + "/fd/"})
    if (p.rfind(self, 0) == 0) return number(p.c_str() + self.size(), fd);
  return false;
}

void close_checked(int fd, const std::string& name) {
  if (::close(fd) != 0 && errno != EINTR) fail(PRT_ERROR_IO, name + ": cannot write (close): " + errno_text(errno));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Sink
// ---------------------------------------------------------------------------------------------

void Sink::write(const char* data, size_t n) {
  if (n >= buffer_.size()) {
    flush();
    emitted_ += n;
    emit(data, n);
    return;
  }
  if (used_ + n > buffer_.size()) flush();
  std::memcpy(buffer_.data() + used_, data, n);
  used_ += n;
}

char* Sink::reserve(size_t n) {
  if (n > buffer_.size()) buffer_.resize(n);
  if (used_ + n > buffer_.size()) flush();
  return buffer_.data() + used_;
}

void Sink::flush() {
  if (used_ == 0) return;
  const size_t n = used_;
  used_ = 0;
  emitted_ += n;
  emit(buffer_.data(), n);
}

void Sink::patch(uint64_t offset, const char* data, size_t n) {
  if (offset > written() || n > written() - offset)
    fail(PRT_ERROR_INTERNAL, "a patch of " + std::to_string(n) + " bytes at " + std::to_string(offset) +
                                 " past the " + std::to_string(written()) + " bytes written");
  flush();
  overwrite(offset, data, n);
}

void Sink::overwrite(uint64_t, const char*, size_t) {
  fail(PRT_ERROR_INTERNAL, "a patch of an output that cannot be rewritten (a pipe, a device)");
}

// ---------------------------------------------------------------------------------------------
// Resolving and writing
// ---------------------------------------------------------------------------------------------

OutputTarget resolve_output(const std::string& path) {
  OutputTarget t;
  std::string cur = path;
  for (int hops = 0; hops < 40; ++hops) {
    int fd = -1;
    if (is_own_descriptor_path(cur, &fd)) {
      t.kind = OutputTarget::kDescriptor;
      t.path = path;
      t.fd = fd;
      return t;
    }
    struct stat st;
    if (::lstat(cur.c_str(), &st) != 0) break;  // a new file (or an error the write reports)
    if (S_ISLNK(st.st_mode)) {
      std::string link(size_t(st.st_size > 0 ? st.st_size : 256) + 1, '\0');
      const ssize_t n = ::readlink(cur.c_str(), link.data(), link.size());
      if (n < 0 || size_t(n) >= link.size()) break;
      link.resize(size_t(n));
      cur = (!link.empty() && link[0] == '/') ? link : join(dirname_of(cur), link);
      continue;
    }
    if (!S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode)) {  // a folder: the rename reports it
      t.kind = OutputTarget::kDirect;
      t.path = cur;
      return t;
    }
    break;
  }
  t.kind = OutputTarget::kReplace;
  t.path = cur;
  return t;
}

void write_file(const std::string& path, std::string_view bytes) {
  write_file(path, [&](Sink& s) { s.write(bytes.data(), bytes.size()); });
}

void write_file(const std::string& path, const Producer& produce) {
  const OutputTarget t = resolve_output(path);
  if (t.kind == OutputTarget::kDescriptor) {
    FdSink sink(t.fd, path, false);
    produce(sink);
    sink.flush();
    return;
  }
  if (t.kind == OutputTarget::kDirect) {
    const int fd = ::open(t.path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) fail(PRT_ERROR_IO, path + ": cannot write: " + errno_text(errno));
    try {
      FdSink sink(fd, path, false);
      produce(sink);
      sink.flush();
    } catch (...) {
      ::close(fd);
      throw;
    }
    close_checked(fd, path);
    return;
  }

  remove_stale_temporaries(dirname_of(t.path));
  const std::string tmp = temporary_name(t.path);
  struct stat old;
  const bool existed = ::stat(t.path.c_str(), &old) == 0;
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) fail(PRT_ERROR_IO, path + ": cannot write (creating " + tmp + "): " + errno_text(errno));
  const int slot = register_temporary(tmp);
  bool open_fd = true;
  try {
    if (existed) (void)::fchmod(fd, old.st_mode & 07777);  // the replaced file keeps its mode
    FdSink sink(fd, path, true, true);
    produce(sink);
    sink.flush();
    if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS)
      fail(PRT_ERROR_IO, path + ": cannot write (fsync): " + errno_text(errno));
    open_fd = false;
    close_checked(fd, path);
    if (::rename(tmp.c_str(), t.path.c_str()) != 0)
      fail(PRT_ERROR_IO, path + ": cannot write (renaming " + tmp + "): " + errno_text(errno));
  } catch (...) {
    if (open_fd) ::close(fd);
    ::unlink(tmp.c_str());
    unregister_temporary(slot);
    throw;
  }
  unregister_temporary(slot);
}

bool parse_temporary_name(const std::string& name, long* pid) {
  const std::string tag = ".prt-tmp.";
  const size_t at = name.rfind(tag);
  if (at == std::string::npos || at == 0) return false;
  const char* p = name.c_str() + at + tag.size();
  long v = 0;
  int digits = 0;
  for (; *p >= '0' && *p <= '9'; ++p, ++digits) v = v * 10 + (*p - '0');
  if (digits == 0 || digits > 9 || *p != '.') return false;
  ++p;
  int seq = 0;
  for (; *p >= '0' && *p <= '9'; ++p) ++seq;
  if (seq == 0 || *p != '\0') return false;
  *pid = v;
  return true;
}

size_t remove_stale_temporaries(const std::string& dir) {
  DIR* d = ::opendir(dir.c_str());
  if (!d) return 0;
  size_t removed = 0;
  const long self = long(getpid());
  while (const dirent* e = ::readdir(d)) {
    long pid = 0;
    if (!parse_temporary_name(e->d_name, &pid) || pid == self || pid <= 0) continue;
    if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to judge)
    if (::unlink(join(dir, e->d_name).c_str()) == 0) ++removed;
  }
  ::closedir(d);
  return removed;
}

void remove_temporaries_now() noexcept {
  for (int i = 0; i < kSlots; ++i)
    if (g_slots[i].state.load() == 2) ::unlink(g_slots[i].path);
}

// ---------------------------------------------------------------------------------------------
// Output sets
// ---------------------------------------------------------------------------------------------

OutputSet::OutputSet(const std::string& dir) : dir_(dir.empty() ? "." : dir) {
  while (dir_.size() > 1 && dir_.back() == '/') dir_.pop_back();
  struct stat st;
  if (::stat(dir_.c_str(), &st) != 0) {
    if (errno != ENOENT) fail(PRT_ERROR_IO, dir_ + ": cannot use the output folder: " + errno_text(errno));
    const std::string parent = dirname_of(dir_);
    struct stat pst;
    if (::stat(parent.c_str(), &pst) != 0 || !S_ISDIR(pst.st_mode))
      fail(PRT_ERROR_IO, dir_ + ": the output folder does not exist, nor does its parent " + parent +
                             " (only the last level is created)");
    if (::mkdir(dir_.c_str(), 0777) != 0 && errno != EEXIST)
      fail(PRT_ERROR_IO, dir_ + ": cannot create the output folder: " + errno_text(errno));
  } else if (!S_ISDIR(st.st_mode)) {
    fail(PRT_ERROR_IO, dir_ + ": the output folder is not a folder");
  }
  // Can files be created and renamed here? Checked now, before any work.
  const std::string probe = temporary_name(join(dir_, ".prt-probe")), moved = temporary_name(join(dir_, ".prt-probe"));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) fail(PRT_ERROR_IO, dir_ + ": cannot create files in the output folder: " + errno_text(errno));
  ::close(fd);
  if (::rename(probe.c_str(), moved.c_str()) != 0) {
    const int e = errno;
    ::unlink(probe.c_str());
    fail(PRT_ERROR_IO, dir_ + ": cannot rename files in the output folder: " + errno_text(e));
  }
  ::unlink(moved.c_str());
  remove_stale_temporaries(dir_);
}

OutputSet::~OutputSet() {
  if (committed_) return;
  for (const Entry& e : entries_) ::unlink(e.staged.c_str());
  for (int i = 0; i < kSlots; ++i) {
    if (g_slots[i].state.load() != 2) continue;
    for (const Entry& e : entries_)
      if (e.staged == g_slots[i].path) unregister_temporary(i);
  }
}

std::string OutputSet::stage(const std::string& name) {
  Entry e;
  e.name = name;
  e.target = resolve_output(join(dir_, name));
  e.staged = temporary_name(e.target.kind == OutputTarget::kReplace ? e.target.path : join(dir_, name));
  register_temporary(e.staged);
  entries_.push_back(e);
  return entries_.back().staged;
}

std::vector<std::string> OutputSet::targets() const {
  std::vector<std::string> out;
  for (const Entry& e : entries_) out.push_back(e.target.kind == OutputTarget::kReplace ? e.target.path : join(dir_, e.name));
  return out;
}

void OutputSet::commit() {
  for (const Entry& e : entries_) {
    struct stat st;
    if (::stat(e.staged.c_str(), &st) != 0)
      fail(PRT_ERROR_INTERNAL, join(dir_, e.name) + ": staged output was not written (" + e.staged + ")");
  }
  // The lock is the folder itself (flock on a descriptor of the folder), so no lock file is left
  // among the outputs; flock is advisory: it orders prt's commits, not other programs' writes.
  const int lock = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (lock < 0) fail(PRT_ERROR_IO, dir_ + ": cannot open the output folder to lock it: " + errno_text(errno));
  while (::flock(lock, LOCK_EX) != 0) {
    if (errno == EINTR) continue;
    const int e = errno;
    ::close(lock);
    fail(PRT_ERROR_IO, dir_ + ": cannot lock the output folder: " + errno_text(e));
  }
  // The renames are not interrupted by the signals the tools clean up on: held back until done.
  sigset_t hold, old;
  sigemptyset(&hold);
  sigaddset(&hold, SIGINT);
  sigaddset(&hold, SIGTERM);
  sigaddset(&hold, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &hold, &old);
  struct Undo {
    std::string target, backup;  // backup empty: the target did not exist (or cannot be kept)
  };
  std::vector<Undo> done;
  std::vector<std::string> backups;
  std::string error;
  // Outputs that are not files (a link to /dev/null, a FIFO) first: they cannot be put back, so
  // a failure there must come before any file is replaced. Copied from their temporary.
  for (const Entry& e : entries_) {
    if (!error.empty() || e.target.kind == OutputTarget::kReplace) continue;
    try {
      std::string bytes;
      const int fd = ::open(e.staged.c_str(), O_RDONLY | O_CLOEXEC);
      if (fd < 0) fail(PRT_ERROR_IO, e.staged + ": cannot read back: " + errno_text(errno));
      char buf[1 << 16];
      for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) != 0;) {
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
          ::close(fd);
          fail(PRT_ERROR_IO, e.staged + ": cannot read back: " + errno_text(errno));
        }
        bytes.append(buf, size_t(n));
      }
      ::close(fd);
      write_file(join(dir_, e.name), bytes);
    } catch (const Error& x) {
      error = x.what();
    }
  }
  for (const Entry& e : entries_) {
    if (!error.empty()) break;
    if (e.target.kind != OutputTarget::kReplace) continue;
    Undo u{e.target.path, {}};
    struct stat st;
    if (::lstat(e.target.path.c_str(), &st) == 0 && S_ISREG(st.st_mode)) {
      u.backup = temporary_name(e.target.path);
      if (::link(e.target.path.c_str(), u.backup.c_str()) != 0) u.backup.clear();
    }
    if (!u.backup.empty()) backups.push_back(u.backup);
    if (::rename(e.staged.c_str(), e.target.path.c_str()) != 0) {
      error = join(dir_, e.name) + ": cannot write (renaming " + e.staged + "): " + errno_text(errno);
      if (!u.backup.empty()) ::unlink(u.backup.c_str()), backups.pop_back();
      break;
    }
    done.push_back(u);
  }
  if (!error.empty()) {  // put back what this run already replaced
    for (auto it = done.rbegin(); it != done.rend(); ++it) {
      if (it->backup.empty()) ::unlink(it->target.c_str());
      else ::rename(it->backup.c_str(), it->target.c_str());
    }
  }
  for (const std::string& b : backups) ::unlink(b.c_str());
  for (const Entry& e : entries_) ::unlink(e.staged.c_str());  // renamed ones are gone already
  for (int i = 0; i < kSlots; ++i) {
    if (g_slots[i].state.load() != 2) continue;
    for (const Entry& e : entries_)
      if (e.staged == g_slots[i].path) unregister_temporary(i);
  }
  committed_ = true;
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  ::close(lock);  // releases the flock
  if (!error.empty()) fail(PRT_ERROR_IO, error);
}

}  // namespace prt
