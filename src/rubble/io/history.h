#pragma once
// Time histories of a run: indentor force, indentor displacement, energies,
// the records the thesis compares (the F_I - y_I and F_R records of Figs
// 4.2, 4.3 and 4.7, and Eq. 2.1 evaluated on them). No equation of its own.
// One row of doubles per record, written twice:
//
// - BASE.csv: a header line of the column names, then one line per record
//   with every value in %.17g (reads back to the same double), flushed at
//   every record: the file to follow a run live or to load with anything.
// - BASE.h5: one extendible, chunked 2D dataset `/history` of doubles
//   (rows x columns), with the column names as the attribute `columns` (a
//   1D array of UTF-8 variable-length strings) and the metadata as
//   attributes of the root group (`seed` uint64, `scene`, `rubble_version`
//   strings). One 2D dataset rather than one per column: a record is then
//   one contiguous write, and a reader gets the table in one read. The file
//   is flushed (H5Fflush) after every record, so a killed run leaves a
//   readable file holding every row recorded before the kill.
//
// The column set is fixed when the writer opens. Column names carry their
// unit in brackets ("t [s]", "F_I [N/m]", "E_kin [J/m]"); the first column
// is the time when a history is to be resumed.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace rubble::io {

/// What a history file says about the run that wrote it.
struct HistoryMetadata {
  std::uint64_t seed = 0;
  std::string scene;
  std::string version = RUBBLE_VERSION;
};

/// A history as read back from its .h5 file.
struct HistoryTable {
  std::vector<std::string> columns;
  std::vector<double> values; ///< row-major, columns.size() per row
  HistoryMetadata metadata;
  std::size_t num_rows() const { return columns.empty() ? 0 : values.size() / columns.size(); }
};

class HistoryWriter {
public:
  /// Creates BASE.csv and BASE.h5 (replacing old ones) with these columns:
  /// for base "out/history", out/history.csv and out/history.h5. Throws
  /// std::invalid_argument on an empty, repeated or unit-less column name,
  /// rubble::InputError naming the file when one cannot be created.
  HistoryWriter(const std::filesystem::path& base, std::vector<std::string> columns,
                const HistoryMetadata& metadata = {});

  /// Reopens the history of a resumed run: keeps its first `keep_rows`
  /// rows (the rows written before the checkpoint the run resumes from),
  /// drops the rest, and appends after them, so that the resumed history is
  /// the one the run would have written had it never stopped. The files must
  /// have exactly these columns and each hold at least `keep_rows` complete
  /// rows (a run killed between its CSV and HDF5 writes has one row more in
  /// the CSV: it is after the checkpoint, and dropped). The metadata of the
  /// original run are kept. Throws rubble::InputError naming the file that
  /// is missing or does not match.
  static HistoryWriter resume(const std::filesystem::path& base, std::vector<std::string> columns,
                              std::int64_t keep_rows);

  HistoryWriter(HistoryWriter&&) noexcept;
  HistoryWriter& operator=(HistoryWriter&&) noexcept;
  ~HistoryWriter();

  /// Appends one row (one value per column, else std::invalid_argument) to
  /// both files and flushes them. Throws rubble::InputError naming the file
  /// when a write fails (e.g. a full disk).
  void record(std::span<const double> row);

  const std::vector<std::string>& columns() const;
  std::int64_t num_rows() const;
  const std::filesystem::path& csv_path() const;
  const std::filesystem::path& h5_path() const;

private:
  struct Impl;
  explicit HistoryWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> _impl;
};

/// Reads a history .h5 file written by HistoryWriter. Throws
/// rubble::InputError naming the path when it cannot be read or does not
/// have the layout above.
HistoryTable read_history_h5(const std::filesystem::path& path);

} // namespace rubble::io
