#include "shared/seq/sequence_guard.hpp"

#include <gtest/gtest.h>

namespace holo::seq {
namespace {

TEST(SequenceGuard, FirstFrameSizeRestartAndJumps) {
    SequenceGuard g(30);
    EXPECT_EQ(g.check(64, 48, 5, false), Reinit::kFirst);
    EXPECT_EQ(g.check(64, 48, 6, false), Reinit::kNone);
    EXPECT_EQ(g.check(64, 48, 36, false), Reinit::kNone);     // a skip of exactly max_gap is bridged
    EXPECT_EQ(g.check(64, 48, 67, false), Reinit::kSeqJump);  // 31 > 30
    EXPECT_EQ(g.check(64, 48, 67, false), Reinit::kSeqJump);  // repeated seq
    EXPECT_EQ(g.check(64, 48, 3, false), Reinit::kSeqJump);   // bag loop
    EXPECT_EQ(g.check(32, 48, 4, false), Reinit::kSize);      // size wins over the flag
    EXPECT_EQ(g.check(32, 48, 5, true), Reinit::kRestart);
    g.forget();
    EXPECT_EQ(g.check(32, 48, 6, false), Reinit::kFirst);
    EXPECT_EQ(reinit_name(Reinit::kSeqJump), "sequence jumped");
}

}  // namespace
}  // namespace holo::seq
