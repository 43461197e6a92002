#pragma once
// Checkpoints: named arrays of doubles and 64-bit integers in one HDF5
// file, written to a temporary file and renamed, so a checkpoint on disk is
// always complete (a run killed while writing keeps the previous one).

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace rubble::io {

struct Checkpoint {
  /// The writer's format version, the file's root attribute
  /// "rubble_checkpoint_format" (0: a file without it, written before the
  /// checkpoints had one). Readers refuse formats they do not read.
  std::int64_t format = 0;
  std::map<std::string, std::vector<double>> reals;
  std::map<std::string, std::vector<std::int64_t>> integers;
  std::map<std::string, std::string> strings;
};

/// Reads the datasets of a checkpoint, naming the file and the dataset in
/// every refusal (rubble::InputError).
struct CheckpointReader {
  const Checkpoint& c;
  const std::filesystem::path& file;
  const std::vector<double>& reals(const std::string& name) const;
  const std::vector<std::int64_t>& integers(const std::string& name) const;
  double real(const std::string& name) const;          ///< a dataset of one value
  std::int64_t integer(const std::string& name) const; ///< a dataset of one value
  const std::string& string(const std::string& name) const;
};

/// Writes the checkpoint atomically. Throws rubble::InputError naming the file.
void write_checkpoint(const std::filesystem::path& file, const Checkpoint& c);
/// Reads a checkpoint. Throws rubble::InputError naming the file when it is
/// missing or not a rubble checkpoint.
Checkpoint read_checkpoint(const std::filesystem::path& file);

} // namespace rubble::io
