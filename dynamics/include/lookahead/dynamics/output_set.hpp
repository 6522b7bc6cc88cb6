#pragma once
/// \file
/// A command's output files, handled so that nothing is lost: every target
/// is checked when it is declared (before any work starts), every file is
/// written to a temporary next to its target, and all of them replace their
/// targets together at the end — or none does. Used by every subcommand of
/// the program; a library user writing several files can use it too.
///
///   OutputSet out;
///   const auto csv = out.add("--csv", csv_path);    // Error now if unusable
///   const auto json = out.add("--json", json_path);
///   ... the work ...
///   out.set(csv, to_csv(table));
///   out.set(json, summary);
///   out.commit();  // both written, or neither replaced

#include <cstddef>
#include <string>
#include <vector>

namespace lookahead {

class OutputSet {
 public:
  using Handle = std::size_t;

  OutputSet() = default;
  /// Removes any temporary an uncommitted set left (after an Error in commit).
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  /// Declares the file target `path`, named by `flag` in messages ("--csv").
  /// "-" is standard output (written at commit, after every file). Throws
  /// Error naming the flag and the path, now, when the target cannot be
  /// written safely: an empty path or one ending in '/'; an existing
  /// directory; a device, FIFO or socket (use "-" for standard output); a
  /// nearest existing ancestor that is not a writable directory (missing
  /// parents are created at commit); a file another target of this set
  /// already names, after symbolic links are followed (two flags on one
  /// file). A symbolic link to a file is written through: the file it names
  /// is replaced and the link stays.
  Handle add(const std::string& flag, const std::string& path);

  /// The content of target `h` (replaces what was set before).
  void set(Handle h, std::string content);

  /// Writes every target that was set: each file's content to a temporary in
  /// its directory, flushed to disk; then renames them all into place and
  /// writes standard output last. When any write fails (a full disk, a
  /// directory that became read-only) every temporary is removed and Error
  /// names the target and the reason: no target was replaced. Targets never
  /// set are left alone.
  void commit();

  /// The file a target is written to (symbolic links followed), "-" for stdout.
  const std::string& resolved(Handle h) const;

 private:
  struct Target {
    std::string flag, path, resolved, temporary, content;
    bool is_set = false;
  };
  void remove_temporaries() noexcept;
  std::vector<Target> targets_;
};

/// Throws Error naming `flag` unless `path` can be a directory this program
/// fills: absent (its nearest existing ancestor a writable directory), or an
/// existing writable directory (not a file, a device or a dangling link).
/// The caller decides what in it may be replaced.
void check_output_directory(const std::string& flag, const std::string& path);

}  // namespace lookahead
