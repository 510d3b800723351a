#include "phri/util/text.h"

#include <gtest/gtest.h>

namespace phri {
namespace {

TEST(SplitListTest, TrimsAndDropsEmptyItems) {
  EXPECT_EQ(SplitList("phi3, phi5,,\tphi6 "), (std::vector<std::string>{"phi3", "phi5", "phi6"}));
  EXPECT_EQ(SplitList("a;b c", ';'), (std::vector<std::string>{"a", "b c"}));
  EXPECT_TRUE(SplitList("").empty());
  EXPECT_TRUE(SplitList(" , ,").empty());
  EXPECT_EQ(SplitList("x"), (std::vector<std::string>{"x"}));
}

}  // namespace
}  // namespace phri
