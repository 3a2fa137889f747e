// Test helpers for Status and StatusOr.
#ifndef ENGRAM_TESTS_TESTING_STATUS_MATCHERS_H_
#define ENGRAM_TESTS_TESTING_STATUS_MATCHERS_H_

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/status.h"

namespace engram::testing {

inline const Status& GetStatus(const Status& s) { return s; }
template <typename T>
const Status& GetStatus(const StatusOr<T>& s) {
  return s.status();
}

MATCHER(IsOk, "") {
  const Status& s = ::engram::testing::GetStatus(arg);
  if (!s.ok()) *result_listener << "status is " << s.ToString();
  return s.ok();
}

MATCHER_P(StatusIs, code, "") {
  const Status& s = ::engram::testing::GetStatus(arg);
  *result_listener << "status is " << s.ToString();
  return s.code() == code;
}

MATCHER_P2(StatusIs, code, message_matcher, "") {
  const Status& s = ::engram::testing::GetStatus(arg);
  *result_listener << "status is " << s.ToString();
  return s.code() == code && ::testing::Matches(message_matcher)(s.message());
}

}  // namespace engram::testing

#define ASSERT_OK(expr) ASSERT_THAT((expr), ::engram::testing::IsOk())
#define EXPECT_OK(expr) EXPECT_THAT((expr), ::engram::testing::IsOk())

#endif  // ENGRAM_TESTS_TESTING_STATUS_MATCHERS_H_
