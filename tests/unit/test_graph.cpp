#include "rubble/graph/AdjacencyList.h"

#include <gtest/gtest.h>

using rubble::graph::AdjacencyList;

TEST(AdjacencyList, LinksMatchOffsets) {
  AdjacencyList<std::int32_t> a({1, 2, 0, 2, 0}, {0, 2, 4, 5});
  EXPECT_EQ(a.num_nodes(), 3);
  EXPECT_EQ(a.num_links(0), 2);
  EXPECT_EQ(a.num_links(2), 1);
  EXPECT_EQ(a.links(1)[1], 2);
  EXPECT_EQ(a.links(2)[0], 0);
}

TEST(AdjacencyList, RejectsInconsistentOffsets) {
  EXPECT_THROW((AdjacencyList<std::int32_t>({1, 2}, {0, 3})), std::invalid_argument);
  EXPECT_THROW((AdjacencyList<std::int32_t>({1, 2}, {0, 2, 1, 2})), std::invalid_argument);
  EXPECT_THROW((AdjacencyList<std::int32_t>({1}, {1, 1})), std::invalid_argument);
}

TEST(AdjacencyList, UniformAndTranspose) {
  // Two triangles sharing edge 1-2.
  auto cells = AdjacencyList<std::int32_t>::uniform({0, 1, 2, 1, 2, 3}, 3);
  ASSERT_EQ(cells.num_nodes(), 2);
  auto n2c = rubble::graph::transpose(cells, 4);
  ASSERT_EQ(n2c.num_nodes(), 4);
  EXPECT_EQ(n2c.num_links(0), 1);
  EXPECT_EQ(n2c.num_links(1), 2);
  EXPECT_EQ(n2c.num_links(3), 1);
  EXPECT_EQ(n2c.links(2)[0], 0);
  EXPECT_EQ(n2c.links(2)[1], 1);
  // Transposing twice gives back the original (its lists are sorted).
  EXPECT_EQ(rubble::graph::transpose(n2c, 2), cells);
  EXPECT_THROW(AdjacencyList<std::int32_t>::uniform({0, 1}, 3), std::invalid_argument);
}
