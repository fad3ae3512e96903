#include <gtest/gtest.h>
#include "eostab/core/math.hpp"
TEST(Math, SigPowKeepsSign) { EXPECT_DOUBLE_EQ(eostab::core::sig_pow(-8.0, 1.0 / 3.0), -2.0); }
