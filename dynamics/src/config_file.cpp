// toml++ is compiled in header-only mode here (its default without the
// pkg-config flags): the library then needs no toml++ at link time, and the
// installed package none at all.
#include <lookahead/dynamics/config_file.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <sstream>

#include <sys/stat.h>

#include <toml++/toml.h>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>

namespace lookahead {

struct ConfigSection::Impl {
  std::string source;
  toml::table root;
  // Every key path a command asked for, per section prefix (present or not):
  // what finish() lists as valid.
  std::map<std::string, std::set<std::string>> asked;
  std::set<std::string> sections;  // section paths that were opened
};

namespace {

const toml::table* as_table(const void* t) {
  return static_cast<const toml::table*>(t);
}

std::string join_path(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    default:
      return "a date or time";
  }
}

std::string where(const toml::node& n) {
  const auto& s = n.source();
  return s.begin.line ? " (line " + std::to_string(s.begin.line) + ")" : "";
}

template <class T>
std::string show(const T& v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

ConfigSection::ConfigSection(std::shared_ptr<Impl> impl, const void* table, std::string prefix)
    : impl_(std::move(impl)), table_(table), prefix_(std::move(prefix)) {}

std::string ConfigSection::path(const std::string& key) const {
  return join_path(prefix_, key);
}

bool ConfigSection::has(const std::string& key) const {
  return table_ && as_table(table_)->contains(key);
}

namespace {

// The node of `key` or nullptr; records that the command knows the key.
const toml::node* lookup(ConfigSection::Impl& impl, const void* table, const std::string& prefix,
                         const std::string& key) {
  impl.asked[prefix].insert(key);
  return table ? as_table(table)->get(key) : nullptr;
}

[[noreturn]] void type_error(const ConfigSection::Impl& impl, const std::string& path,
                             const toml::node& n, const std::string& wanted) {
  throw make_error(impl.source, ": ", path, where(n), " must be ", wanted, ", not ", type_name(n));
}

double number_of(const ConfigSection::Impl& impl, const std::string& path, const toml::node& n) {
  if (auto i = n.value_exact<int64_t>()) return static_cast<double>(*i);
  if (auto d = n.value_exact<double>()) return *d;
  type_error(impl, path, n, "a number");
}

long long integer_of(const ConfigSection::Impl& impl, const std::string& path,
                     const toml::node& n) {
  if (auto i = n.value_exact<int64_t>()) return *i;
  type_error(impl, path, n, "an integer");
}

template <class T>
void check_range(const ConfigSection::Impl& impl, const std::string& path, const toml::node& n, T v,
                 T lo, T hi) {
  if (!(v >= lo && v <= hi))
    throw make_error(impl.source, ": ", path, where(n), " = ", show(v), " is out of range [",
                     show(lo), ", ", show(hi), "]");
}

}  // namespace

void ConfigSection::read(const std::string& key, double& value, double lo, double hi) {
  const toml::node* n = lookup(*impl_, table_, prefix_, key);
  if (!n) return;
  const double v = number_of(*impl_, path(key), *n);
  check_range(*impl_, path(key), *n, v, lo, hi);
  value = v;
}

void ConfigSection::read(const std::string& key, long long& value, long long lo, long long hi) {
  const toml::node* n = lookup(*impl_, table_, prefix_, key);
  if (!n) return;
  const long long v = integer_of(*impl_, path(key), *n);
  check_range(*impl_, path(key), *n, v, lo, hi);
  value = v;
}

void ConfigSection::read(const std::string& key, int& value, int lo, int hi) {
  long long v = value;
  read(key, v, lo, hi);
  value = static_cast<int>(v);
}

void ConfigSection::read(const std::string& key, bool& value) {
  const toml::node* n = lookup(*impl_, table_, prefix_, key);
  if (!n) return;
  if (auto b = n->value_exact<bool>()) {
    value = *b;
    return;
  }
  type_error(*impl_, path(key), *n, "true or false");
}

void ConfigSection::read(const std::string& key, std::string& value,
                         const std::vector<std::string>& allowed) {
  const toml::node* n = lookup(*impl_, table_, prefix_, key);
  if (!n) return;
  auto s = n->value_exact<std::string>();
  if (!s) type_error(*impl_, path(key), *n, "a string");
  if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), *s) == allowed.end())
    throw make_error(impl_->source, ": ", path(key), where(*n), " = '", *s,
                     "' is not valid (valid: ", join(allowed), ")");
  value = *s;
}

void ConfigSection::read(const std::string& key, std::vector<double>& value, double lo, double hi) {
  const toml::node* n = lookup(*impl_, table_, prefix_, key);
  if (!n) return;
  const toml::array* a = n->as_array();
  if (!a) type_error(*impl_, path(key), *n, "an array of numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const std::string p = path(key) + "[" + std::to_string(i) + "]";
    const double v = number_of(*impl_, p, (*a)[i]);
    check_range(*impl_, p, (*a)[i], v, lo, hi);
    out.push_back(v);
  }
  value = std::move(out);
}

void ConfigSection::read(const std::string& key, std::vector<int>& value, int lo, int hi) {
  const toml::node* n = lookup(*impl_, table_, prefix_, key);
  if (!n) return;
  const toml::array* a = n->as_array();
  if (!a) type_error(*impl_, path(key), *n, "an array of integers");
  std::vector<int> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const std::string p = path(key) + "[" + std::to_string(i) + "]";
    const long long v = integer_of(*impl_, p, (*a)[i]);
    check_range<long long>(*impl_, p, (*a)[i], v, lo, hi);
    out.push_back(static_cast<int>(v));
  }
  value = std::move(out);
}

void ConfigSection::read_numbers(const std::string& key, std::vector<double>& value) {
  const toml::node* n = lookup(*impl_, table_, prefix_, key);
  if (!n) return;
  if (!n->as_array()) {
    value = {number_of(*impl_, path(key), *n)};
    return;
  }
  const toml::array& a = *n->as_array();
  std::vector<double> out;
  for (std::size_t i = 0; i < a.size(); ++i)
    out.push_back(number_of(*impl_, path(key) + "[" + std::to_string(i) + "]", a[i]));
  value = std::move(out);
}

std::vector<std::string> ConfigSection::keys() const {
  std::vector<std::string> out;
  if (!table_) return out;
  for (auto&& [k, v] : *as_table(table_)) out.emplace_back(k.str());
  return out;
}

ConfigSection ConfigSection::section(const std::string& name) {
  const std::string p = path(name);
  impl_->asked[prefix_].insert(name);
  impl_->sections.insert(p);
  const toml::node* n = table_ ? as_table(table_)->get(name) : nullptr;
  if (!n) return ConfigSection(impl_, nullptr, p);
  if (!n->as_table()) type_error(*impl_, p, *n, "a table ([" + p + "])");
  return ConfigSection(impl_, n->as_table(), p);
}

ConfigFile::ConfigFile() : impl_(std::make_shared<ConfigSection::Impl>()) {
  impl_->source = "(defaults)";
}

ConfigFile ConfigFile::parse(const std::string& text, const std::string& source) {
  ConfigFile f;
  f.impl_->source = source;
  try {
    f.impl_->root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw make_error(source, " line ", e.source().begin.line, ", column ", e.source().begin.column,
                     ": ", e.description());
  }
  return f;
}

ConfigFile ConfigFile::load(const std::string& path, const std::string& flag) {
  const std::string who = flag.empty() ? std::string() : flag + ": ";
  if (path.empty()) throw make_error(who, "the path of the configuration file is empty");
  // Checked before reading: a directory reads as empty text and a device
  // never ends, and neither is a configuration.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw make_error(who, "cannot read '", path, "': ", std::strerror(errno));
  if (S_ISDIR(st.st_mode))
    throw make_error(who, "'", path, "' is a directory, not a configuration file");
  if (!S_ISREG(st.st_mode))
    throw make_error(who, "'", path, "' is not a regular file (a device, FIFO or socket)");
  if (st.st_size > kMaxBytes)
    throw make_error(who, "'", path, "' has ", st.st_size, " bytes, more than a configuration (",
                     kMaxBytes, " at most)");
  return parse(read_text_file(path), path);
}

ConfigSection ConfigFile::root() {
  return ConfigSection(impl_, &impl_->root, "");
}

const std::string& ConfigFile::source() const {
  return impl_->source;
}

namespace {

void collect_unknown(const ConfigSection::Impl& impl, const toml::table& t,
                     const std::string& prefix, std::vector<std::string>& out) {
  const auto asked = impl.asked.find(prefix);
  for (auto&& [k, v] : t) {
    const std::string key(k.str());
    const std::string p = join_path(prefix, key);
    const bool known = asked != impl.asked.end() && asked->second.count(key);
    if (!known) {
      std::string valid =
          asked == impl.asked.end()
              ? "none"
              : join(std::vector<std::string>(asked->second.begin(), asked->second.end()));
      out.push_back("'" + p + "'" + where(v) + " (valid" +
                    (prefix.empty() ? "" : " in [" + prefix + "]") + ": " + valid + ")");
    } else if (v.is_table() && impl.sections.count(p)) {
      collect_unknown(impl, *v.as_table(), p, out);
    }
  }
}

}  // namespace

void ConfigFile::finish() const {
  std::vector<std::string> unknown;
  collect_unknown(*impl_, impl_->root, "", unknown);
  if (unknown.empty()) return;
  throw make_error(impl_->source, ": unknown key", unknown.size() > 1 ? "s " : " ",
                   join(unknown, "; "));
}

}  // namespace lookahead
