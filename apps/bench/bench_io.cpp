// Output costs: one VTU frame of a 2D mesh, one history record (CSV + HDF5,
// both flushed). Files go to the system temporary directory.
#include "rubble/common/format.h"
#include "rubble/common/random.h"
#include "rubble/io/history.h"
#include "rubble/io/vtk.h"

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

namespace {

namespace fs = std::filesystem;
using namespace rubble;

fs::path bench_dir() {
  const auto d = fs::temp_directory_path() / ("rubble-bench-io-" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

/// n x n unit squares, two tri3 each, one body.
mesh::Mesh grid(int n) {
  std::vector<double> x;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) x.insert(x.end(), {double(i), double(j), 0.0});
  std::vector<std::int32_t> cells;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::int32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      cells.insert(cells.end(), {a, b, d, a, d, c});
    }
  const auto nc = static_cast<std::int32_t>(cells.size() / 3);
  return mesh::Mesh(2, mesh::CellType::tri3, std::move(x),
                    graph::AdjacencyList<std::int32_t>::uniform(std::move(cells), 3),
                    std::vector<std::int32_t>(nc, 0), {0}, {"ice"});
}

void BM_WriteVtu(benchmark::State& state) {
  const auto m = grid(static_cast<int>(state.range(0)));
  Random rng(1);
  std::vector<double> x(m.x().begin(), m.x().end()), v(x.size(), 0.0);
  for (std::size_t i = 0; i < x.size(); i += 3) {
    x[i] += 0.01 * rng.uniform();
    x[i + 1] += 0.01 * rng.uniform();
    v[i] = rng.normal();
    v[i + 1] = rng.normal();
  }
  std::vector<double> stress(3 * static_cast<std::size_t>(m.num_cells()));
  for (auto& s : stress) s = rng.normal(0.0, 1e5);
  const std::vector<io::Field> cell_fields{{"stress [Pa]", 3, stress}};
  const auto dir = bench_dir();
  const auto file = dir / "frame.vtu";
  for (auto _ : state) io::write_vtu(file, m, x, v, {}, cell_fields);
  state.counters["cells"] = m.num_cells();
  state.counters["MiB"] = static_cast<double>(fs::file_size(file)) / (1 << 20);
  fs::remove_all(dir);
}
BENCHMARK(BM_WriteVtu)->Arg(100)->Arg(300)->Unit(benchmark::kMillisecond);

void BM_HistoryRecord(benchmark::State& state) {
  const auto dir = bench_dir();
  std::vector<std::string> columns{"t [s]"};
  for (int k = 1; k < state.range(0); ++k) columns.push_back(cat("q", k, " [-]"));
  Random rng(2);
  std::vector<double> row(columns.size());
  {
    io::HistoryWriter h(dir / "history", columns);
    double t = 0.0;
    for (auto _ : state) {
      row[0] = t += 1e-3;
      for (std::size_t k = 1; k < row.size(); ++k) row[k] = rng.normal();
      h.record(row);
    }
  }
  fs::remove_all(dir);
}
BENCHMARK(BM_HistoryRecord)->Arg(10)->Unit(benchmark::kMicrosecond);

} // namespace
