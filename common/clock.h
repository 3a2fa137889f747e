// The wall clock as engram writes it: UTC ISO 8601 with milliseconds
// ("2026-12-16T18:14:51.123Z"), the one format of every stored and logged
// time (knowledge rows, the audit log, exports, log lines); and the CPU
// time of the calling thread, which per-stage timings report so that the
// stages of one answer add up on one core. Thread-safe.
#ifndef ENGRAM_COMMON_CLOCK_H_
#define ENGRAM_COMMON_CLOCK_H_

#include <string>

namespace engram {

/// The current UTC time as ISO 8601 with milliseconds.
std::string UtcNowIso8601();

/// CPU seconds the calling thread has used (CLOCK_THREAD_CPUTIME_ID).
double ThreadCpuSeconds();

}  // namespace engram

#endif  // ENGRAM_COMMON_CLOCK_H_
