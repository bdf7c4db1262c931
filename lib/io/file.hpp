// The one writer of prt's outputs (docs/reliability.md section 10): where bytes go for a path,
// every write checked, temporaries that never outlive the process by accident, and output sets
// whose files replace the old ones together or not at all.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace prt {

// Where a write to a path goes (resolve_output):
//  - kReplace: a regular file or a path that does not exist yet, symbolic links followed to
//    their final target: the bytes go to a temporary beside the target, which is flushed and
//    renamed onto it (readers see the old file or the new one, never a part; a link stays a
//    link, its target is replaced).
//  - kDescriptor: one of this process's own descriptors (/dev/stdout, /dev/stderr, /dev/fd/N,
//    /proc/self/fd/N, /proc/PID/fd/N of this process): written to that descriptor.
//  - kDirect: anything else that exists and is not a regular file (a character device such as
//    /dev/full or /dev/null, a FIFO): opened for writing and written directly.
struct OutputTarget {
  enum Kind { kReplace, kDescriptor, kDirect } kind = kReplace;
  std::string path;  // the final target (kReplace: after following links), else the path given
  int fd = -1;       // kDescriptor
};
OutputTarget resolve_output(const std::string& path);

// A byte sink in 1 MiB blocks. Errors are thrown (PRT_ERROR_IO naming the output) from write or
// finish, never ignored.
class Sink {
 public:
  virtual ~Sink() = default;
  void write(const char* data, size_t n);
  void write(std::string_view s) { write(s.data(), s.size()); }
  // Space for at most `n` bytes at the end of the buffer; commit(k) keeps k of them.
  char* reserve(size_t n);
  void commit(size_t k) { used_ += k; }
  void flush();
  // The bytes written so far (emitted and buffered).
  uint64_t written() const { return emitted_ + used_; }
  // Whether patch() can overwrite bytes already written (a regular file, memory), not a pipe.
  virtual bool seekable() const { return false; }
  // Overwrites n bytes at `offset`, all within the bytes written so far (a file format's table
  // of offsets, known only once what follows it is written: OpenEXR's). A sink that is not
  // seekable throws PRT_ERROR_INTERNAL.
  void patch(uint64_t offset, const char* data, size_t n);

 protected:
  virtual void emit(const char* data, size_t n) = 0;
  // Overwrites emitted bytes (flush() has run; offset + n <= the bytes emitted).
  virtual void overwrite(uint64_t offset, const char* data, size_t n);
  std::vector<char> buffer_ = std::vector<char>(size_t(1) << 20);
  size_t used_ = 0;
  uint64_t emitted_ = 0;
};

// A sink that keeps everything in memory (for tests and small texts).
class StringSink final : public Sink {
 public:
  std::string text;
  const std::string& str() {
    flush();
    return text;
  }
  bool seekable() const override { return true; }

 protected:
  void emit(const char* data, size_t n) override { text.append(data, n); }
  void overwrite(uint64_t offset, const char* data, size_t n) override { text.replace(size_t(offset), n, data, n); }
};

using Producer = std::function<void(Sink&)>;

// Writes what `produce` emits to `path` by the rule of resolve_output. Every write, flush, sync
// and close is checked: PRT_ERROR_IO naming `path` and the reason (a full disk, /dev/full, a
// closed pipe). On failure a kReplace target is left as it was and the temporary is removed.
// Before writing, stale temporaries of processes that no longer exist are removed from the
// target's folder.
void write_file(const std::string& path, const Producer& produce);
void write_file(const std::string& path, std::string_view bytes);

// Temporary files are named TARGET.prt-tmp.PID.SEQ. True for such a name (a file name, no
// folder), with its pid.
bool parse_temporary_name(const std::string& name, long* pid);
// Removes the temporaries in `dir` whose process no longer exists. Returns how many.
size_t remove_stale_temporaries(const std::string& dir);

// Removes every temporary this process has made and not yet renamed or removed (its writers'
// and its output sets'). Async-signal-safe: for SIGINT/SIGTERM handlers (prt_remove_temporaries).
void remove_temporaries_now() noexcept;

// The files of one run written as one set (a bake's light.txt, transport.txt, transport.prtt).
// The constructor prepares the folder: creates it when its parent exists (one level, as mkdir),
// checks that files can be created and renamed there (so a read-only folder fails before any
// work), and removes stale temporaries. stage() gives the temporary path where an output is
// written (beside its final target, links followed); commit() takes an advisory lock (flock on the
// folder itself) so that concurrent runs into one folder serialise, and renames every staged
// file onto its target with SIGINT/SIGTERM/SIGHUP held back; if a rename fails, the targets
// already replaced are put back from hard-link backups. Destroying an uncommitted set removes
// its temporaries: a failed run replaces nothing.
class OutputSet {
 public:
  explicit OutputSet(const std::string& dir);
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  const std::string& dir() const { return dir_; }
  // Returns the temporary path to write the output `name` (a file name in the folder) to. A
  // name whose target is not a regular file (a link to /dev/null, a FIFO) is written directly
  // at commit: stage() then returns a temporary that commit() copies to it.
  std::string stage(const std::string& name);
  // The final path of every staged output, in stage order.
  std::vector<std::string> targets() const;
  void commit();

 private:
  struct Entry {
    std::string name, staged;
    OutputTarget target;
  };
  std::string dir_;
  std::vector<Entry> entries_;
  bool committed_ = false;
};

}  // namespace prt
