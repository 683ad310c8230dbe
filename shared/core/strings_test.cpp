#include "shared/core/strings.hpp"

#include <gtest/gtest.h>

namespace holo::strings {
namespace {

using V = std::vector<std::string>;

TEST(Strings, SplitDropsEmptyPieces) {
    EXPECT_EQ(split("a,b,c"), (V{"a", "b", "c"}));
    EXPECT_EQ(split(",a,,b,"), (V{"a", "b"}));
    EXPECT_EQ(split(""), V{});
    EXPECT_EQ(split(",,,"), V{});
    EXPECT_EQ(split("one"), V{"one"});
}

TEST(Strings, SplitTakesAnySeparator) {
    EXPECT_EQ(split("/usr/lib:/opt", ':'), (V{"/usr/lib", "/opt"}));
    EXPECT_EQ(split("a b", ','), V{"a b"});
}

}  // namespace
}  // namespace holo::strings
