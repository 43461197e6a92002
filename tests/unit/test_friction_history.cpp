// The friction history store (contact/friction_history.h): rows follow
// their pairs through a new pair list, new pairs start at zero, pairs that
// left drop theirs, and the rows with a force go to a checkpoint and back.
#include "rubble/contact/friction_history.h"

#include <gtest/gtest.h>

using rubble::contact::FrictionHistory;
using rubble::contact::IndexPair;

TEST(FrictionHistory, RowsFollowTheirPairsThroughANewList) {
  FrictionHistory h(3); // a 3D history: one tangential vector per body pair
  const std::vector<IndexPair> first{{0, 1}, {0, 2}, {1, 2}};
  h.remap(first);
  ASSERT_TRUE(h.matches(3));
  EXPECT_FALSE(h.matches(2));
  for (std::size_t i = 0; i < 9; ++i) h.values()[i] = static_cast<double>(i + 1);
  // (0, 2) leaves, (0, 3) and (2, 3) arrive.
  const std::vector<IndexPair> second{{0, 1}, {0, 3}, {1, 2}, {2, 3}};
  h.remap(second);
  ASSERT_TRUE(h.matches(4));
  const std::vector<double> expect{1, 2, 3, 0, 0, 0, 7, 8, 9, 0, 0, 0};
  EXPECT_EQ(std::vector<double>(h.values(), h.values() + 12), expect);
  EXPECT_EQ(h.nonzero(), 6);
}

TEST(FrictionHistory, SavedRowsComeBackOntoARebuiltList) {
  FrictionHistory h(2);
  const std::vector<IndexPair> pairs{{0, 1}, {0, 2}, {3, 4}};
  h.remap(pairs);
  h.values()[2] = -1.5; // pair (0, 2)
  h.values()[5] = 2.0;  // pair (3, 4)
  std::vector<std::int32_t> ids;
  std::vector<double> values;
  h.save(ids, values);
  // Only the rows with a force.
  EXPECT_EQ(ids, (std::vector<std::int32_t>{0, 2, 3, 4}));
  EXPECT_EQ(values, (std::vector<double>{-1.5, 0.0, 0.0, 2.0}));
  FrictionHistory r(2);
  r.load(ids, values);
  r.remap(pairs);
  EXPECT_EQ(std::vector<double>(r.values(), r.values() + 6),
            std::vector<double>(h.values(), h.values() + 6));
  r.clear();
  EXPECT_TRUE(r.matches(0));
}
