#include "rubble/mesh/structured.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"

namespace rubble::mesh {

Mesh rectangles(std::span<const RectBlock> blocks, std::vector<std::string> material_names) {
  std::vector<double> x;
  std::vector<std::int32_t> cells, cell_body, body_material;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const RectBlock& r = blocks[b];
    if (r.nx < 1 || r.ny < 1 || !(r.width > 0) || !(r.height > 0))
      throw InputError(cat("block ", b, ": needs positive size and at least one cell each way"));
    const auto base = static_cast<std::int32_t>(x.size() / 3);
    for (int j = 0; j <= r.ny; ++j)
      for (int i = 0; i <= r.nx; ++i)
        x.insert(x.end(), {r.x0 + r.width * i / r.nx, r.y0 + r.height * j / r.ny, 0.0});
    auto id = [&](int i, int j) { return base + j * (r.nx + 1) + i; };
    for (int j = 0; j < r.ny; ++j)
      for (int i = 0; i < r.nx; ++i) {
        const std::int32_t a = id(i, j), bb = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
        if ((i + j) % 2 == 0)
          cells.insert(cells.end(), {a, bb, c, a, c, d});
        else
          cells.insert(cells.end(), {a, bb, d, bb, c, d});
        cell_body.insert(cell_body.end(), 2, static_cast<std::int32_t>(b));
      }
    body_material.push_back(r.material);
  }
  return Mesh(2, CellType::tri3, std::move(x),
              graph::AdjacencyList<std::int32_t>::uniform(std::move(cells), 3),
              std::move(cell_body), std::move(body_material), std::move(material_names));
}

} // namespace rubble::mesh
