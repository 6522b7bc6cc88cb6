// `lookahead report`: installing a finished report in place. The report is
// written into a temporary directory next to DIR and swapped in, so an
// interrupted run never leaves a half-written report and never destroys the
// previous one; what a killed run left behind is removed by the next.
#include <algorithm>
#include <cerrno>
#include <csignal>

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>

#include "report.hpp"

namespace lookahead::cli::report {

namespace fs = std::filesystem;

// An earlier report is a directory whose summary.json has our schema.
void check_replaceable(const fs::path& dir) {
  if (!fs::exists(dir)) return;
  if (!fs::is_directory(dir)) throw make_error("--out: '", dir.string(), "' is not a directory");
  if (fs::is_empty(dir)) return;
  const fs::path summary = dir / "summary.json";
  bool ours = false;
  if (fs::exists(summary)) {
    try {
      ours = nlohmann::json::parse(read_text_file(summary.string())).value("schema", "") ==
             std::string(kSchema);
    } catch (const std::exception&) {
      ours = false;
    }
  }
  if (!ours)
    throw make_error("--out: '", dir.string(),
                     "' exists and is not a lookahead report (no summary.json with schema ",
                     kSchema, "); choose another directory so nothing of yours is replaced");
}

// Moves the finished report at `tmp` to `dir`, atomically replacing an
// earlier one (Linux renameat2 RENAME_EXCHANGE), then removes the old one.
void install_report(const fs::path& tmp, const fs::path& dir) {
  if (!fs::exists(dir)) {
    fs::rename(tmp, dir);
    return;
  }
  if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, dir.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(tmp);  // now holds the previous report
    return;
  }
  // A file system without exchange: move the old report aside first.
  const fs::path old = tmp.string() + ".old";
  fs::rename(dir, old);
  fs::rename(tmp, dir);
  fs::remove_all(old);
}

// The temporary directory of this process for the report at `dir`.
fs::path temporary_for(const fs::path& dir) {
  return dir.parent_path() / ("." + dir.filename().string() + ".tmp-" + std::to_string(::getpid()));
}

// Removes what a killed earlier run for `dir` left behind: sibling
// directories ".<name>.tmp-<pid>" (and their ".old") whose process is gone.
// Returns how many it removed. Directories of a live process are left alone.
int remove_stale_temporaries(const fs::path& dir) {
  const fs::path parent = dir.parent_path();
  if (!fs::is_directory(parent)) return 0;
  const std::string prefix = "." + dir.filename().string() + ".tmp-";
  int removed = 0;
  for (const auto& entry : fs::directory_iterator(parent)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_directory() || name.rfind(prefix, 0) != 0) continue;
    std::string pid_text = name.substr(prefix.size());
    if (pid_text.size() > 4 && pid_text.compare(pid_text.size() - 4, 4, ".old") == 0)
      pid_text.resize(pid_text.size() - 4);
    if (pid_text.empty() || pid_text.size() > 9 ||
        !std::all_of(pid_text.begin(), pid_text.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    const auto pid = static_cast<pid_t>(std::stol(pid_text));
    if (pid == ::getpid()) continue;  // removed by the caller before it writes
    if (pid > 0 && ::kill(pid, 0) != 0 && errno == ESRCH) {
      std::error_code ec;
      fs::remove_all(entry.path(), ec);
      if (!ec) ++removed;
    }
  }
  return removed;
}

}  // namespace lookahead::cli::report
