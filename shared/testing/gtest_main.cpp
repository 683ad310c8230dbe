// The main of every gtest executable (holo_add_gtest links it instead of GTest::gtest_main).
//
// When a suite's SetUpTestSuite (or a global environment's SetUp) fails, GoogleTest skips the
// suite's tests and prints "[  SKIPPED ]" for each, and CTest's pattern for discovered tests reads
// that line as a skip whatever the exit code: a fixture that failed (a replay that timed out)
// turned into a green skip. This main ends such a test as a failure before the line is printed:
// its listener sees the test's end first (GoogleTest reports end events in reverse order of the
// listeners), names the failed set-up and exits 1. A clean GTEST_SKIP stays a skip, and
// scripts/test.sh fails the run on any skip.
#include <cstdio>
#include <cstdlib>

#include <gtest/gtest.h>

namespace {

class FailedSetUpIsFailure : public ::testing::EmptyTestEventListener {
    void OnTestEnd(const ::testing::TestInfo& test) override {
        const ::testing::UnitTest& u = *::testing::UnitTest::GetInstance();
        if (!test.result()->Skipped()) return;
        const ::testing::TestSuite* suite = u.current_test_suite();
        const bool suite_failed = suite && suite->ad_hoc_test_result().Failed();
        const bool environment_failed = u.ad_hoc_test_result().Failed();
        if (!suite_failed && !environment_failed) return;
        std::printf("[  FAILED  ] %s.%s: not run because %s failed (see above)\n", test.test_suite_name(),
                    test.name(), suite_failed ? "the suite's SetUpTestSuite" : "a global environment's SetUp");
        std::fflush(stdout);
        std::fflush(stderr);
        std::_Exit(1);  // before the default printer writes the skip line CTest would match
    }
};

}  // namespace

int main(int argc, char** argv) {
    ::testing::InitGoogleTest(&argc, argv);
    ::testing::UnitTest::GetInstance()->listeners().Append(new FailedSetUpIsFailure);
    return RUN_ALL_TESTS();
}
