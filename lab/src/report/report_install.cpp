// `lookahead report`: what a report directory is, and installing a finished
// report in place. The report is written into a temporary directory next to
// DIR and swapped in, so an interrupted run never leaves a half-written
// report and never destroys the previous one; what a killed run left behind
// is removed by the next. A report owns exactly the files its manifest
// (.lookahead-report) lists: a later report replaces those and nothing else.
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include <fcntl.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/output_set.hpp>

#include <lookahead/lab/report.hpp>

namespace lookahead::lab::report {

namespace fs = std::filesystem;

namespace {

// The files (relative, '/'-separated) a manifest lists; nullopt when `dir`
// has no manifest or one of another format.
std::optional<std::set<std::string>> read_manifest(const fs::path& dir) {
  const fs::path path = dir / kManifestName;
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line) || line != kManifestFormat) return std::nullopt;
  std::set<std::string> files;
  while (std::getline(in, line))
    if (!line.empty()) files.insert(line);
  return files;
}

// Every entry under `dir` (relative, sorted), without following links.
std::vector<std::string> entries_of(const fs::path& dir, const std::string& given) {
  std::vector<std::string> out;
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, ec), end;
  for (; !ec && it != end; it.increment(ec))
    out.push_back(it->path().lexically_relative(dir).generic_string());
  if (ec) throw make_error("--out: cannot list '", given, "': ", ec.message());
  std::sort(out.begin(), out.end());
  return out;
}

// Whether `entry` is something the manifest's report wrote: a listed file,
// the manifest, or a directory on the way to a listed file.
bool owned(const std::string& entry, const std::set<std::string>& files) {
  if (entry == kManifestName || files.count(entry)) return true;
  const std::string prefix = entry + "/";
  const auto it = files.lower_bound(prefix);
  return it != files.end() && it->compare(0, prefix.size(), prefix) == 0;
}

// The directory a report at `path` lands in: symbolic links of the last
// component followed (a link to a report is written through and stays a
// link), '.' and '..' and a trailing '/' dropped.
fs::path resolve_directory(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::absolute(path, ec).lexically_normal();
  if (ec) throw make_error("--out: cannot use '", path, "': ", ec.message());
  if (p.filename().empty()) p = p.parent_path();
  for (int hops = 0;; ++hops) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) break;
    if (hops == 40) throw make_error("--out: '", path, "' is a loop of symbolic links");
    const fs::path next = fs::read_symlink(p, ec);
    if (ec) throw make_error("--out: cannot read the link '", p.string(), "': ", ec.message());
    p = (next.is_absolute() ? next : p.parent_path() / next).lexically_normal();
    if (p.filename().empty()) p = p.parent_path();
  }
  const fs::path w = fs::weakly_canonical(p, ec);
  if (ec) throw make_error("--out: cannot use '", path, "': ", ec.message());
  return w;
}

// Removes from the former report at `old` what its manifest lists, then its
// emptied directories. Returns true when nothing else was in it.
bool remove_report_files(const fs::path& old) {
  std::error_code ec;
  const auto files = read_manifest(old);
  if (files) {
    for (const std::string& f : *files) fs::remove(old / f, ec);
    // Directories deepest first; one that still holds something stays.
    std::vector<fs::path> dirs;
    for (const std::string& f : *files)
      for (fs::path d = fs::path(f).parent_path(); !d.empty(); d = d.parent_path())
        dirs.push_back(old / d);
    std::sort(dirs.begin(), dirs.end(), [](const fs::path& a, const fs::path& b) {
      return std::distance(a.begin(), a.end()) > std::distance(b.begin(), b.end());
    });
    for (const fs::path& d : dirs) fs::remove(d, ec);
    fs::remove(old / kManifestName, ec);
  }
  fs::remove(old, ec);  // only when empty
  return !fs::exists(old, ec);
}

}  // namespace

fs::path report_directory(const std::string& out) {
  // The target and the directory it is swapped in: both checked before any
  // experiment runs, so an hour of work is never lost to an unusable --out.
  check_output_directory("--out", out);
  const fs::path dir = resolve_directory(out);
  if (dir.filename().empty() || dir == dir.parent_path())
    throw make_error("--out: '", out, "' cannot be a report directory (the file system root)");
  for (fs::path p = dir.parent_path();; p = p.parent_path()) {
    struct stat st {};
    if (::stat(p.c_str(), &st) == 0) {
      if (::access(p.c_str(), W_OK | X_OK) != 0)
        throw make_error("--out: cannot write a report at '", out, "': directory '", p.string(),
                         "' is not writable (", std::strerror(errno),
                         "); the report is written next to its directory and swapped in");
      break;
    }
    if (p == p.parent_path()) break;
  }
  return dir;
}

// A directory may be replaced when it is absent or empty, or when it holds
// nothing but what its manifest lists. A summary.json alone does not make a
// report: a file of someone else's may be called that.
void check_replaceable(const fs::path& dir, const std::string& given) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec)) throw make_error("--out: '", given, "' is not a directory");
  const std::vector<std::string> entries = entries_of(dir, given);
  if (entries.empty()) return;
  const auto files = read_manifest(dir);
  if (!files)
    throw make_error("--out: '", given, "' exists and is not a lookahead report (no ",
                     kManifestName, " manifest; it holds '", entries.front(),
                     "'); choose another directory so nothing of yours is replaced");
  for (const std::string& e : entries)
    if (!owned(e, *files))
      throw make_error("--out: '", given, "' holds '", e,
                       "', which the report there did not write (not in its ", kManifestName,
                       "); move it out or choose another directory: nothing was replaced");
}

void write_manifest(const fs::path& tmp) {
  std::string text = std::string(kManifestFormat) + "\n";
  for (const std::string& e : entries_of(tmp, tmp.string())) {
    std::error_code ec;
    if (!fs::is_directory(fs::symlink_status(tmp / e, ec))) text += e + "\n";
  }
  OutputSet out;
  out.set(out.add("--out", (tmp / kManifestName).string()), text);
  out.commit();
}

// Moves the finished report at `tmp` to `dir`, atomically replacing an
// earlier one (Linux renameat2 RENAME_EXCHANGE), then removes the files of
// the old one. Anything else found in it (a file added while this run
// worked) is kept in a directory beside, whose path is returned.
std::optional<fs::path> install_report(const fs::path& tmp, const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) {
    fs::rename(tmp, dir, ec);
    if (ec)
      throw make_error("--out: cannot move the report to '", dir.string(), "': ", ec.message());
    return std::nullopt;
  }
  fs::path old = tmp;
  if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, dir.c_str(), RENAME_EXCHANGE) != 0) {
    // A file system without exchange: move the old report aside first.
    old = tmp.string() + ".old";
    fs::rename(dir, old, ec);
    if (ec)
      throw make_error("--out: cannot move the earlier report at '", dir.string(),
                       "' aside: ", ec.message(), " (it is unchanged)");
    fs::rename(tmp, dir, ec);
    if (ec) {
      const std::string why = ec.message();
      fs::rename(old, dir, ec);
      throw make_error("--out: cannot move the report to '", dir.string(), "': ", why,
                       " (the earlier report is back in place)");
    }
  }
  if (remove_report_files(old)) return std::nullopt;
  const fs::path kept =
      dir.parent_path() / (dir.filename().string() + ".kept-" + std::to_string(::getpid()));
  fs::rename(old, kept, ec);
  return ec ? old : kept;
}

// The temporary directory of this process for the report at `dir`.
fs::path cells_directory_for(const fs::path& dir) {
  return dir.parent_path() / ("." + dir.filename().string() + ".cells");
}

fs::path temporary_for(const fs::path& dir) {
  return dir.parent_path() / ("." + dir.filename().string() + ".tmp-" + std::to_string(::getpid()));
}

// Removes what a killed earlier run for `dir` left behind: sibling
// directories ".<name>.tmp-<pid>" (and their ".old") whose process is gone.
// Returns how many it removed. Directories of a live process are left alone.
int remove_stale_temporaries(const fs::path& dir) {
  const fs::path parent = dir.parent_path();
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) return 0;
  const std::string prefix = "." + dir.filename().string() + ".tmp-";
  int removed = 0;
  fs::directory_iterator it(parent, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const fs::directory_entry& entry = *it;
    const std::string name = entry.path().filename().string();
    std::error_code kind;
    if (!entry.is_directory(kind) || name.rfind(prefix, 0) != 0) continue;
    std::string pid_text = name.substr(prefix.size());
    if (pid_text.size() > 4 && pid_text.compare(pid_text.size() - 4, 4, ".old") == 0)
      pid_text.resize(pid_text.size() - 4);
    if (pid_text.empty() || pid_text.size() > 9 ||
        !std::all_of(pid_text.begin(), pid_text.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    const auto pid = static_cast<pid_t>(std::stol(pid_text));
    if (pid == ::getpid()) continue;  // removed by the caller before it writes
    if (pid > 0 && ::kill(pid, 0) != 0 && errno == ESRCH) {
      std::error_code gone;
      fs::remove_all(entry.path(), gone);
      if (!gone) ++removed;
    }
  }
  return removed;
}

}  // namespace lookahead::lab::report
