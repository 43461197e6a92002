#include "tests/support/support.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace fs = std::filesystem;

namespace rubble::test {

namespace {

// Letters, digits and ._- as they are; anything else (a parameterised
// test's '/') as '_'.
std::string file_name_part(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-') c = '_';
  return out;
}

bool keep_dirs() {
  const char* v = std::getenv("RUBBLE_KEEP_TEST_DIRS");
  return v && std::string(v) == "1";
}

} // namespace

TempDir::TempDir(const std::string& tag) : _owner(static_cast<long>(::getpid())) {
  static std::atomic<int> count{0};
  std::string name = "rubble_";
  if (const auto* info = ::testing::UnitTest::GetInstance()->current_test_info())
    name += std::string(info->test_suite_name()) + "." + info->name();
  if (!tag.empty()) {
    if (name.back() != '_') name += '_';
    name += tag;
  }
  for (const long n : {_owner, static_cast<long>(count++)}) name += '_' + std::to_string(n);
  _path = fs::temp_directory_path() / file_name_part(name);
  fs::remove_all(_path); // left by a killed process of the same id
  fs::create_directories(_path);
}

TempDir::~TempDir() {
  if (static_cast<long>(::getpid()) != _owner) return;
  if (keep_dirs()) {
    std::cerr << "RUBBLE_KEEP_TEST_DIRS: kept " << _path.string() << "\n";
    return;
  }
  std::error_code ec;
  fs::remove_all(_path, ec);
  if (!ec) return;
  // A test that took the permissions away from a directory of its own:
  // give them back, then remove.
  fs::permissions(_path, fs::perms::owner_all, fs::perm_options::add, ec);
  for (auto it = fs::recursive_directory_iterator(_path, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
    if (it->is_directory(ec))
      fs::permissions(it->path(), fs::perms::owner_all, fs::perm_options::add, ec);
  fs::remove_all(_path, ec);
}

std::vector<std::string> TempDir::entries() const {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(_path)) names.push_back(e.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

CliResult run_shell(const std::string& command) {
  // One log per process and call: ctest runs tests in parallel processes.
  static std::atomic<int> calls{0};
  const fs::path log = fs::temp_directory_path() / ("rubble_cli_" + std::to_string(::getpid()) +
                                                    "_" + std::to_string(calls++) + ".log");
  const int status = std::system((command + " > " + log.string() + " 2>&1").c_str());
  CliResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(log);
  std::error_code ec;
  fs::remove(log, ec);
  return r;
}

CliResult run_cli(const std::string& args, const std::string& prefix) {
  return run_shell((prefix.empty() ? "" : prefix + " ") + RUBBLE_BINARY + " " + args);
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
  out.close();
  if (!out) ADD_FAILURE() << file.string() << ": cannot write the file";
  return file;
}

bool History::has(const std::string& name) const {
  return std::find(columns.begin(), columns.end(), name) != columns.end();
}

std::size_t History::index(const std::string& name, std::source_location where) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it != columns.end()) return static_cast<std::size_t>(it - columns.begin());
  std::string there;
  for (const auto& c : columns) there += (there.empty() ? "'" : ", '") + c + "'";
  throw std::out_of_range(std::string(where.file_name()) + ":" + std::to_string(where.line()) +
                          ": the history has no column '" + name +
                          "'; its columns: " + (there.empty() ? "(none)" : there));
}

std::vector<double> History::column(const std::string& name, std::source_location where) const {
  const std::size_t c = index(name, where);
  std::vector<double> out;
  out.reserve(num_rows());
  for (std::size_t r = 0; r < num_rows(); ++r) out.push_back(at(r, c));
  return out;
}

namespace {

// The fields of a CSV line, an empty one wherever two commas meet or the
// line ends in one.
std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out;
  std::size_t p = 0;
  for (std::size_t q; (q = line.find(',', p)) != std::string::npos; p = q + 1)
    out.push_back(line.substr(p, q - p));
  out.push_back(line.substr(p));
  return out;
}

History read_csv(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot read the history");
  History h;
  std::string line;
  if (!std::getline(in, line)) return h;
  h.columns = fields(line);
  for (std::size_t n = 2; std::getline(in, line); ++n) {
    const auto row = fields(line);
    if (row.size() != h.columns.size()) {
      ADD_FAILURE() << file.string() << ": line " << n << ": " << row.size() << " fields for "
                    << h.columns.size() << " columns: '" << line << "'";
      continue;
    }
    for (const auto& f : row) {
      char* end = nullptr;
      const double v = std::strtod(f.c_str(), &end);
      if (end == f.c_str() || *end != '\0')
        ADD_FAILURE() << file.string() << ": line " << n << ": not a number: '" << f << "'";
      h.values.push_back(v);
    }
  }
  return h;
}

} // namespace

History read_history(const fs::path& file) {
  if (file.extension() == ".csv") return read_csv(file);
  return io::read_history_h5(file);
}

} // namespace rubble::test
