// Descriptors for the evaluation, computed once per view and kept.
//
// A DescriptorSpec names one descriptor configuration: GOOD with any bin
// count and sign rule, or PCL's ESF or VFH (the baselines). ComputeFeatures
// reads every view file once and computes every requested spec for it, on
// a few threads, so that ten experiments (and several learners) share one
// pass over the data; with a cache directory the results also persist on
// disk, keyed by the spec and a hash of the file's bytes.
// GOOD results do not depend on the thread count. (PCL's ESF seeds its own
// sampler from the clock, so ESF is not reproducible run to run.)
// Thread-safe: no shared state.
#ifndef ENGRAM_TOOLS_EVAL_FEATURES_H_
#define ENGRAM_TOOLS_EVAL_FEATURES_H_

#include <functional>
#include <string>
#include <vector>

#include "common/status.h"
#include "perception/colour_histogram.h"
#include "perception/good.h"

namespace engram::eval {

enum class DescriptorKind { kGood, kEsf, kVfh, kColour };

struct DescriptorSpec {
  DescriptorKind kind = DescriptorKind::kGood;
  /// Used when kind == kGood.
  perception::GoodParams good;
  /// Used when kind == kColour.
  perception::ColourParams colour;
  /// "good15-third_moment", "esf", "vfh", "colour-hsv8": a file-name-safe
  /// label.
  std::string Label() const;
};

/// Parses "good" (15 bins, third-moment signs), "good:BINS",
/// "good:BINS:SIGN_RULE", "esf", "vfh" or "colour:SPACE:BINS[:joint]" (a
/// colour histogram, perception/colour_histogram.h; a view without colour
/// gets an empty one, not an error). InvalidArgument otherwise.
StatusOr<DescriptorSpec> ParseDescriptorSpec(const std::string& text);

/// One view's descriptor, or why it has none (too few points, unreadable).
struct Features {
  Status status;
  std::vector<float> values;
  /// GOOD's points_used; the finite point count for ESF and VFH.
  size_t points_used = 0;
};

/// Features of every view, by view id (the index into the path list).
using FeatureStore = std::vector<Features>;

struct FeatureOptions {
  int threads = 1;
  /// Empty: no disk cache.
  std::string cache_dir;
  /// Called now and then with (views done, total).
  std::function<void(size_t, size_t)> progress;
};

/// Computes `specs` for every file in `paths`: result[s][v] is spec s of
/// view v. Per-view failures are kept in Features::status (the evaluation
/// leaves those views out); the call itself fails only for bad options or
/// an unusable cache directory (Internal).
StatusOr<std::vector<FeatureStore>> ComputeFeatures(
    const std::vector<std::string>& paths,
    const std::vector<DescriptorSpec>& specs, const FeatureOptions& options);

}  // namespace engram::eval

#endif  // ENGRAM_TOOLS_EVAL_FEATURES_H_
