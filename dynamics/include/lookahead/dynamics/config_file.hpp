#pragma once
/// \file
/// TOML configuration files (toml++) read into option structs. Every key a
/// reader understands is read through ConfigSection::read, which checks the
/// type and range and names the key and file on error; finish() then rejects
/// any key nobody read, so a typo is an error instead of a silent default.
/// (A project-wide basic, like the CSV files: the program's commands and the
/// libraries' own configuration readers, e.g. rl/muzero's, share it.)
///
///     ConfigFile file = ConfigFile::load("muzero.toml");
///     ConfigSection train = file.root().section("train");
///     train.read("batch_size", opts.batch_size, 1, 4096);
///     file.finish();   // Error: "muzero.toml: unknown key 'train.bach_size' ..."

#include <memory>
#include <string>
#include <vector>

namespace lookahead {

class ConfigFile;

/// A table of the file (the root or a [section]); absent sections are empty.
class ConfigSection {
 public:
  /// Reads `key` into `value` if present (else leaves the default). Error
  /// naming "<file>: <path.key>" when the type is wrong or out of [lo, hi].
  void read(const std::string& key, double& value, double lo, double hi);
  void read(const std::string& key, int& value, int lo, int hi);
  void read(const std::string& key, long long& value, long long lo, long long hi);
  void read(const std::string& key, bool& value);
  /// `allowed` empty: any string.
  void read(const std::string& key, std::string& value,
            const std::vector<std::string>& allowed = {});
  void read(const std::string& key, std::vector<double>& value, double lo, double hi);
  void read(const std::string& key, std::vector<int>& value, int lo, int hi);
  /// A number or an array of numbers, as a list (one number: a list of one).
  void read_numbers(const std::string& key, std::vector<double>& value);
  /// The keys present in this section, sorted.
  std::vector<std::string> keys() const;
  /// A sub-table; Error when `name` exists but is not a table.
  ConfigSection section(const std::string& name);
  bool has(const std::string& key) const;
  /// "train.batch_size" style path of a key in this section.
  std::string path(const std::string& key) const;

  struct Impl;  // opaque: the parsed file and the keys asked for

 private:
  friend class ConfigFile;
  ConfigSection(std::shared_ptr<Impl> impl, const void* table, std::string prefix);
  std::shared_ptr<Impl> impl_;
  const void* table_;  // a toml::table, or nullptr for an absent section
  std::string prefix_;
};

class ConfigFile {
 public:
  /// Parses a file; Error with the path, line and column of a syntax error.
  /// The path must name a regular file (or a link to one) of at most
  /// kMaxBytes: a directory, a device or a FIFO is an Error, never an empty
  /// configuration. `flag` (e.g. "--config") starts the message of such an
  /// error when given; errors in the content name the file and the key.
  static ConfigFile load(const std::string& path, const std::string& flag = "");
  /// Larger than any configuration a person writes; keeps `--config
  /// /dev/zero`-style mistakes from reading without end.
  static constexpr long long kMaxBytes = 16LL << 20;
  /// Parses text; `source` names it in errors.
  static ConfigFile parse(const std::string& text, const std::string& source);
  /// An empty configuration (every read keeps its default).
  ConfigFile();
  ConfigSection root();
  /// Error listing every key that was never read (with the valid keys of its
  /// section), so misspelt keys are never ignored.
  void finish() const;
  const std::string& source() const;

 private:
  std::shared_ptr<ConfigSection::Impl> impl_;
};

}  // namespace lookahead
