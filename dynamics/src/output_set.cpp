#include <lookahead/dynamics/output_set.hpp>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

namespace {

namespace fs = std::filesystem;

// What kind of thing `p` is, without following a final symbolic link.
std::string kind_of(const struct stat& st) {
  if (S_ISDIR(st.st_mode)) return "a directory";
  if (S_ISCHR(st.st_mode)) return "a character device";
  if (S_ISBLK(st.st_mode)) return "a block device";
  if (S_ISFIFO(st.st_mode)) return "a FIFO";
  if (S_ISSOCK(st.st_mode)) return "a socket";
  if (S_ISLNK(st.st_mode)) return "a symbolic link";
  return "a file";
}

// The path a write to `path` lands on: symbolic links followed as far as
// they go (a dangling link names the file it would create). Error for a
// loop or a path the system cannot resolve.
fs::path resolve(const std::string& flag, const std::string& path) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  if (ec) throw make_error(flag, ": cannot use '", path, "': ", ec.message());
  fs::path p = absolute;
  for (int hops = 0;; ++hops) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) break;
    if (hops == 40) throw make_error(flag, ": '", path, "' is a loop of symbolic links");
    const fs::path next = fs::read_symlink(p, ec);
    if (ec) throw make_error(flag, ": cannot read the link '", p.string(), "': ", ec.message());
    p = next.is_absolute() ? next : p.parent_path() / next;
  }
  const fs::path w = fs::weakly_canonical(p, ec);
  if (ec) {
    if (ec.value() == ELOOP) throw make_error(flag, ": '", path, "' is a loop of symbolic links");
    throw make_error(flag, ": cannot use '", path, "': ", ec.message());
  }
  return w;
}

// Error unless the nearest existing ancestor of `dir` (itself included) is a
// directory this process may create files in.
void check_writable_ancestor(const std::string& flag, const std::string& path, fs::path dir) {
  while (true) {
    struct stat st {};
    if (::stat(dir.c_str(), &st) == 0) {
      if (!S_ISDIR(st.st_mode))
        throw make_error(flag, ": cannot write '", path, "': '", dir.string(), "' is ", kind_of(st),
                         ", not a directory");
      if (::access(dir.c_str(), W_OK | X_OK) != 0)
        throw make_error(flag, ": cannot write '", path, "': directory '", dir.string(),
                         "' is not writable (", std::strerror(errno), ")");
      return;
    }
    if (errno != ENOENT)
      throw make_error(flag, ": cannot write '", path, "': '", dir.string(),
                       "': ", std::strerror(errno));
    if (!dir.has_parent_path() || dir.parent_path() == dir)
      throw make_error(flag, ": cannot write '", path, "': no existing directory above it");
    dir = dir.parent_path();
  }
}

// Writes `content` to a new file `tmp` and flushes it to disk; returns
// errno (0 on success).
int write_new_file(const fs::path& tmp, const std::string& content) {
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) return errno;
  const char* p = content.data();
  std::size_t left = content.size();
  int err = 0;
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      err = errno;
      break;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  return err;
}

}  // namespace

OutputSet::~OutputSet() {
  remove_temporaries();
}

void OutputSet::remove_temporaries() noexcept {
  for (Target& t : targets_) {
    if (t.temporary.empty()) continue;
    ::unlink(t.temporary.c_str());
    t.temporary.clear();
  }
}

OutputSet::Handle OutputSet::add(const std::string& flag, const std::string& path) {
  Target t;
  t.flag = flag;
  t.path = path;
  if (path.empty()) throw make_error(flag, ": the path is empty");
  if (path == "-") {
    for (const Target& o : targets_)
      if (o.resolved == "-")
        throw make_error(flag, " and ", o.flag, " both write to standard output ('-')");
    t.resolved = "-";
    targets_.push_back(std::move(t));
    return targets_.size() - 1;
  }
  if (path.back() == '/')
    throw make_error(flag, ": '", path, "' ends in '/': give the name of a file");
  const fs::path target = resolve(flag, path);
  struct stat st {};
  if (::stat(target.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode))
      throw make_error(flag, ": '", path, "' is ", kind_of(st), ", not a file",
                       S_ISDIR(st.st_mode) ? "" : " (use '-' for standard output)");
  } else if (errno != ENOENT && errno != ENOTDIR) {
    throw make_error(flag, ": cannot use '", path, "': ", std::strerror(errno));
  }
  check_writable_ancestor(flag, path, target.parent_path());
  t.resolved = target.string();
  for (const Target& o : targets_)
    if (o.resolved == t.resolved)
      throw make_error(flag, " and ", o.flag, " both write '", t.resolved,
                       "': give each output its own file");
  targets_.push_back(std::move(t));
  return targets_.size() - 1;
}

void OutputSet::set(Handle h, std::string content) {
  if (h >= targets_.size()) throw make_error("OutputSet: no target ", h);
  targets_[h].content = std::move(content);
  targets_[h].is_set = true;
}

const std::string& OutputSet::resolved(Handle h) const {
  if (h >= targets_.size()) throw make_error("OutputSet: no target ", h);
  return targets_[h].resolved;
}

void OutputSet::commit() {
  // First every file to its temporary: a failure here replaces nothing.
  for (std::size_t i = 0; i < targets_.size(); ++i) {
    Target& t = targets_[i];
    if (!t.is_set || t.resolved == "-") continue;
    const fs::path target(t.resolved);
    std::error_code ec;
    fs::create_directories(target.parent_path(), ec);
    if (ec) {
      remove_temporaries();
      throw make_error(t.flag, ": cannot create the directory '", target.parent_path().string(),
                       "': ", ec.message());
    }
    const fs::path tmp =
        target.parent_path() / ("." + target.filename().string() + ".tmp." +
                                std::to_string(::getpid()) + "." + std::to_string(i));
    ::unlink(tmp.c_str());  // a leftover of a killed run with our pid
    const int err = write_new_file(tmp, t.content);
    if (err != 0) {
      ::unlink(tmp.c_str());
      remove_temporaries();
      throw make_error(t.flag, ": cannot write '", t.path, "': ", std::strerror(err),
                       " (no output was replaced)");
    }
    t.temporary = tmp.string();
  }
  // Then every rename: each is atomic and every temporary is complete, so
  // only a failing rename (rare: the directory changed under us) can leave
  // some targets replaced and others not; the message says how many.
  int replaced = 0;
  for (Target& t : targets_) {
    if (t.temporary.empty()) continue;
    if (::rename(t.temporary.c_str(), t.resolved.c_str()) != 0) {
      const int err = errno;
      remove_temporaries();
      throw make_error(t.flag, ": cannot replace '", t.path, "': ", std::strerror(err), " (",
                       replaced, " other output(s) already replaced)");
    }
    t.temporary.clear();
    ++replaced;
  }
  for (const Target& t : targets_) {
    if (!t.is_set || t.resolved != "-") continue;
    std::cout << t.content;
    std::cout.flush();
    if (!std::cout) throw make_error(t.flag, ": writing to standard output failed");
  }
}

void check_output_directory(const std::string& flag, const std::string& path) {
  if (path.empty()) throw make_error(flag, ": the path is empty");
  const fs::path dir = resolve(flag, path);
  struct stat st {};
  if (::stat(dir.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode))
      throw make_error(flag, ": '", path, "' is ", kind_of(st), ", not a directory");
    if (::access(dir.c_str(), W_OK | X_OK) != 0)
      throw make_error(flag, ": directory '", path, "' is not writable (", std::strerror(errno),
                       ")");
    return;
  }
  if (errno != ENOENT && errno != ENOTDIR)
    throw make_error(flag, ": cannot use '", path, "': ", std::strerror(errno));
  check_writable_ancestor(flag, path, dir.parent_path());
}

}  // namespace lookahead
