add_library(engram_common status.cc flags.cc clock.cc)
engram_target_options(engram_common PCH std)
