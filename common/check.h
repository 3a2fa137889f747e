// KS_CHECK: assertions for bugs in engram's own code.
//
// Always armed (also in Release). A failed check prints the condition, the
// place and the streamed message to stderr and aborts. Never use it to check
// data that comes from a request, a file or the database: those return a
// Status instead.
#ifndef ENGRAM_COMMON_CHECK_H_
#define ENGRAM_COMMON_CHECK_H_

#include <sstream>

namespace engram::internal {

class CheckFailure {
 public:
  CheckFailure(const char* condition, const char* file, int line);
  [[noreturn]] ~CheckFailure();
  std::ostream& stream() { return stream_; }

 private:
  std::ostringstream stream_;
};

// Lets `KS_CHECK(c) << x;` compile to a single expression.
struct Voidify {
  void operator&(std::ostream&) {}
};

}  // namespace engram::internal

#define KS_CHECK(condition)                                                  \
  (condition)                                                                \
      ? (void)0                                                              \
      : ::engram::internal::Voidify() &                                      \
            ::engram::internal::CheckFailure(#condition, __FILE__, __LINE__) \
                .stream()

#endif  // ENGRAM_COMMON_CHECK_H_
