// Comparing effective scenes (scene/compare.h): the keys that differ, and a
// hash independent of comments, order and number formatting.
#include "rubble/common/error.h"
#include "rubble/scene/compare.h"

#include <gtest/gtest.h>

using namespace rubble;

TEST(SceneCompare, DifferingKeysNameEveryChangedAddedOrRemovedLeaf) {
  const std::string a = "# a\n[contact]\nfriction = 0.1\npenalty = 1e9\n[time]\ndt = 1e-5\n";
  const std::string b =
      "[time]\ndt = 1.0e-5\n[contact]\npenalty = 1000000000.0\nfriction = 0.4\n[extra]\nk = 1\n";
  const auto d = scene::differing_keys(a, "a", b, "b");
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0], "contact.friction");
  EXPECT_EQ(d[1], "extra.k");
  EXPECT_TRUE(scene::differing_keys(a, "a", a + "# comment\n", "b").empty());
  // An integer and a float of the same value are different TOML values.
  EXPECT_EQ(scene::differing_keys("k = 1", "a", "k = 1.0", "b").size(), 1u);
  EXPECT_EQ(scene::differing_keys("k = [1.0, 2.0]", "a", "k = [1.0, 3.0]", "b").size(), 1u);
}

TEST(SceneCompare, HashIgnoresFormattingAndFollowsValues) {
  const std::string a = "[a]\nx = 0.1\ny = \"s\"\n";
  const std::string b = "# other comment\n[a]\ny = \"s\"\nx = 1e-1\n";
  EXPECT_EQ(scene::scene_hash(a, "a"), scene::scene_hash(b, "b"));
  EXPECT_NE(scene::scene_hash(a, "a"), scene::scene_hash("[a]\nx = 0.2\ny = \"s\"\n", "c"));
  EXPECT_EQ(scene::scene_hash(a, "a").size(), 16u);
  EXPECT_THROW(scene::scene_hash("x = = 1", "bad.toml"), InputError);
}

TEST(SceneCompare, OnlyDurationStrokeAndOutputsMayChangeOnResume) {
  EXPECT_TRUE(scene::may_change_on_resume("time.duration"));
  EXPECT_TRUE(scene::may_change_on_resume("indentor.stroke"));
  EXPECT_TRUE(scene::may_change_on_resume("output.interval"));
  EXPECT_FALSE(scene::may_change_on_resume("time.dt"));
  EXPECT_FALSE(scene::may_change_on_resume("contact.friction"));
  EXPECT_FALSE(scene::may_change_on_resume("outputs"));
}
