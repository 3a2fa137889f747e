// A PLY header checked before PCL's PLY reader sees the file.
//
// PCL's reader (Debian's libpcl_io, built with assertions) aborts the
// process on some headers it accepts: colour channels of a vertex that are
// not red, green, blue in that order, once each, make its colour callback
// write outside the point and assert. This check refuses them, and a
// header without vertex x, y and z (which PCL reads into a point of no
// bytes), before PCL is called. Everything else is left to PCL.
// Pure functions: thread-safe.
#ifndef ENGRAM_PERCEPTION_PLY_HEADER_H_
#define ENGRAM_PERCEPTION_PLY_HEADER_H_

#include <string>
#include <string_view>

#include "common/status.h"

namespace engram::perception {

/// `head`: the file's first bytes, at least up to its end_header line.
/// InvalidArgument saying what is wrong: not a PLY file, no end_header,
/// no vertex x, y or z, colour channels PCL's reader cannot read.
Status CheckPlyHeader(std::string_view head);

/// CheckPlyHeader on the first 64 KiB of the file at `path`; NotFound if it
/// cannot be read.
Status CheckPlyFileHeader(const std::string& path);

}  // namespace engram::perception

#endif  // ENGRAM_PERCEPTION_PLY_HEADER_H_
