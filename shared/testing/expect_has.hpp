#pragma once
// expect_has: a gtest expectation that a text (an error message, a command's output) holds every
// one of several pieces. Header-only and the one part of shared/testing that includes gtest.

#include <initializer_list>
#include <string>

#include <gtest/gtest.h>

namespace holo::testing {

/// EXPECT that each of `needles` occurs in `text`; a failure names the missing piece and shows
/// the text.
inline void expect_has(const std::string& text, std::initializer_list<std::string> needles) {
    for (const std::string& n : needles)
        EXPECT_NE(text.find(n), std::string::npos) << "missing '" << n << "' in:\n" << text;
}

}  // namespace holo::testing
