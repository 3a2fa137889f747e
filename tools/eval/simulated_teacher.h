// The simulated teacher: the open-ended evaluation protocol of Chauhan and
// Seabra Lopes as used by Kasaei et al. (docs/design.md section 9).
//
// The teacher introduces categories one at a time (3 views each), asks the
// learner about unseen views of the known categories in turn, corrects
// every wrong answer, and introduces the next category once the protocol
// accuracy (over the last 3n answers, n = categories known) is strictly
// above 0.67 and every known category has been asked at least once. It
// stops with "lack of data" when no category or no unseen view is left, or
// with "breakpoint" after 100 asks without the accuracy above the
// threshold.
//
// The teacher only talks to a Learner, by view id: an in-process model over
// cached descriptors, or engramd over HTTP, plug in the same way.
// RunSimulatedTeacher is deterministic for a seed and thread-compatible (it
// drives one learner; run experiments in parallel with separate learners).
#ifndef ENGRAM_TOOLS_EVAL_SIMULATED_TEACHER_H_
#define ENGRAM_TOOLS_EVAL_SIMULATED_TEACHER_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"

namespace engram::eval {

/// Identifies one object view of the dataset; what it maps to (a cached
/// descriptor, a file to upload) is the learner's business.
using ViewId = size_t;

/// The categories and, for each, its views.
struct TeacherDataset {
  std::vector<std::string> categories;
  std::vector<std::vector<ViewId>> views;
};

/// What the teacher needs from an agent. Implementations report their own
/// failures (a server that went away) as a Status; the experiment then stops
/// with that error.
class Learner {
 public:
  virtual ~Learner() = default;
  /// teach-category: `view` is an instance of `category` (new or known).
  virtual Status Teach(ViewId view, const std::string& category) = 0;
  /// correct-category, after a wrong answer about `view`. By default the
  /// same update as Teach (docs/design.md section 4).
  virtual Status Correct(ViewId view, const std::string& category) {
    return Teach(view, category);
  }
  /// ask-category: the learner's category for `view`.
  virtual StatusOr<std::string> Ask(ViewId view) = 0;
};

struct TeacherParams {
  /// Seeds the order of the categories and of the views inside each.
  uint64_t seed = 1;
  /// Views taught when a category is introduced.
  int initial_views = 3;
  /// tau: introduce the next category when the protocol accuracy is
  /// strictly above this.
  double threshold = 0.67;
  /// The protocol accuracy is over the last window_factor * n answers.
  int window_factor = 3;
  /// Stop after this many asks without the accuracy above tau (once more
  /// than window_factor * n asks were made since the last introduction).
  int breakpoint = 100;
  /// The open-set variant: before each category after the first is
  /// introduced, ask about its first view and record whether the answer is
  /// kUnknownAnswer (not counted in QCI, GCA or APA).
  bool probe_new_categories = false;
};

/// The answer of a learner that knows the object is none of its categories.
inline constexpr const char* kUnknownAnswer = "Unknown";

/// OK, or InvalidArgument naming the field.
Status ValidateParams(const TeacherParams& params);

enum class StopReason { kLackOfData, kBreakpoint };
/// "lack of data" or "breakpoint", as in the paper's table.
std::string_view StopReasonName(StopReason reason);

/// One question/correction iteration.
struct Iteration {
  /// 1-based count of asks in the whole experiment.
  int ask = 0;
  ViewId view = 0;
  std::string category;  // the truth
  std::string answer;
  bool correct = false;
  /// The protocol accuracy after this answer.
  double protocol_accuracy = 0;
  /// Categories known (introduced) when it was asked.
  int known_categories = 0;
};

/// A category introduction.
struct Introduction {
  /// Asks made before it (0 for the first two categories).
  int after_asks = 0;
  std::string category;
  /// Categories known after it.
  int known_categories = 0;
  /// Views taught (initial_views, fewer if the category has fewer).
  int views_taught = 0;
  /// TeacherParams::probe_new_categories: whether it was probed, and
  /// answered Unknown.
  bool probed = false;
  bool probe_unknown = false;
};

struct ExperimentResult {
  uint64_t seed = 0;
  /// The shuffled order in which categories were (or would have been)
  /// introduced.
  std::vector<std::string> category_order;
  std::vector<Introduction> introductions;
  std::vector<Iteration> iterations;
  /// The protocol accuracy at each threshold crossing and, when the run
  /// stopped in the middle of learning a category, at the stop: APA is their
  /// mean.
  std::vector<double> recorded_accuracies;
  StopReason stop = StopReason::kLackOfData;
  /// True when every category of the dataset was introduced and learned.
  bool all_learned = false;

  /// QCI: asks.
  int qci = 0;
  /// TLC: categories introduced.
  int tlc = 0;
  int corrections = 0;
  /// Views stored by the learner: introductions plus corrections.
  int stored_views = 0;
  /// AIC = stored_views / tlc.
  double aic = 0;
  /// GCA = correct answers / asks (0 without asks).
  double gca = 0;
  /// APA = mean of recorded_accuracies (0 if none).
  double apa = 0;
  /// Open-set probes made and answered Unknown.
  int probes = 0;
  int probes_unknown = 0;
};

/// Runs one experiment of the protocol against `learner` (which must start
/// empty). InvalidArgument for bad params, fewer than 2 categories, a
/// category without views, or a view id listed twice; any error the learner
/// returns is passed on with the iteration it happened at.
StatusOr<ExperimentResult> RunSimulatedTeacher(const TeacherDataset& dataset,
                                               Learner& learner,
                                               const TeacherParams& params);

/// Mean and sample standard deviation (0 for a single value).
struct MeanStd {
  double mean = 0;
  double std = 0;
};
MeanStd ComputeMeanStd(const std::vector<double>& values);

/// The paper's table row over several experiments.
struct ExperimentSummary {
  int runs = 0;
  MeanStd qci, tlc, aic, gca, apa;
  int lack_of_data = 0;
  int breakpoint = 0;
  /// Runs with every category learned.
  int all_learned = 0;
  /// Over all runs: probes answered Unknown / probes (0 without probes).
  double probe_unknown_rate = 0;
  int probes = 0;
};
ExperimentSummary Summarize(const std::vector<ExperimentResult>& results);

}  // namespace engram::eval

#endif  // ENGRAM_TOOLS_EVAL_SIMULATED_TEACHER_H_
