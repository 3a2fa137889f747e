#include "tools/eval/simulated_teacher.h"

#include <cmath>
#include <set>

#include "common/random.h"

namespace engram::eval {

Status ValidateParams(const TeacherParams& p) {
  if (p.initial_views < 1) {
    return InvalidArgumentError("initial_views must be at least 1");
  }
  if (!(p.threshold >= 0 && p.threshold < 1)) {
    return InvalidArgumentError("threshold must be in [0, 1)");
  }
  if (p.window_factor < 1) {
    return InvalidArgumentError("window_factor must be at least 1");
  }
  if (p.breakpoint < 1) {
    return InvalidArgumentError("breakpoint must be at least 1");
  }
  return OkStatus();
}

std::string_view StopReasonName(StopReason reason) {
  return reason == StopReason::kLackOfData ? "lack of data" : "breakpoint";
}

StatusOr<ExperimentResult> RunSimulatedTeacher(const TeacherDataset& dataset,
                                               Learner& learner,
                                               const TeacherParams& params) {
  RETURN_IF_ERROR(ValidateParams(params));
  const size_t num_categories = dataset.categories.size();
  if (num_categories < 2 || dataset.views.size() != num_categories) {
    return InvalidArgumentError(
        "dataset: need at least 2 categories, each with its views");
  }
  std::set<ViewId> seen;
  for (size_t c = 0; c < num_categories; ++c) {
    if (dataset.views[c].empty()) {
      return InvalidArgumentError("dataset: category '" +
                                  dataset.categories[c] + "' has no views");
    }
    for (ViewId v : dataset.views[c]) {
      if (!seen.insert(v).second) {
        return InvalidArgumentError("dataset: view " + std::to_string(v) +
                                    " listed twice");
      }
    }
  }

  Rng rng(params.seed);
  std::vector<size_t> order(num_categories);
  for (size_t c = 0; c < num_categories; ++c) order[c] = c;
  rng.Shuffle(order);
  std::vector<std::vector<ViewId>> views = dataset.views;
  for (auto& v : views) rng.Shuffle(v);
  std::vector<size_t> next_view(num_categories, 0);

  ExperimentResult result;
  result.seed = params.seed;
  for (size_t c : order) result.category_order.push_back(dataset.categories[c]);
  std::vector<size_t> known;
  int correct_answers = 0;

  auto introduce = [&](size_t category) -> Status {
    known.push_back(category);
    Introduction intro;
    intro.after_asks = result.qci;
    intro.category = dataset.categories[category];
    intro.known_categories = static_cast<int>(known.size());
    if (params.probe_new_categories && known.size() > 1 &&
        next_view[category] < views[category].size()) {
      // The open-set probe: what does the learner say about a view of a
      // category it has never been taught? The view is then taught as usual.
      ASSIGN_OR_RETURN(std::string answer,
                       learner.Ask(views[category][next_view[category]]));
      intro.probed = true;
      intro.probe_unknown = answer == kUnknownAnswer;
      ++result.probes;
      result.probes_unknown += intro.probe_unknown ? 1 : 0;
    }
    while (intro.views_taught < params.initial_views &&
           next_view[category] < views[category].size()) {
      const ViewId v = views[category][next_view[category]++];
      RETURN_IF_ERROR(learner.Teach(v, intro.category)
                          .WithContext("teaching view " + std::to_string(v)));
      ++intro.views_taught;
      ++result.stored_views;
    }
    result.introductions.push_back(std::move(intro));
    return OkStatus();
  };

  RETURN_IF_ERROR(introduce(order[0]));
  size_t next_category = 1;
  bool stopped = false;
  while (!stopped) {
    if (next_category == num_categories) {
      result.stop = StopReason::kLackOfData;
      result.all_learned = true;
      break;
    }
    RETURN_IF_ERROR(introduce(order[next_category++]));
    const int n = static_cast<int>(known.size());
    const int window = params.window_factor * n;
    std::vector<bool> results;  // since this introduction
    int window_correct = 0;
    int k = 0, last_success = 0;
    size_t c = 0;
    while (true) {
      const size_t category = known[c];
      if (next_view[category] == views[category].size()) {
        result.stop = StopReason::kLackOfData;
        if (k > 0) {
          result.recorded_accuracies.push_back(
              result.iterations.back().protocol_accuracy);
        }
        stopped = true;
        break;
      }
      const ViewId v = views[category][next_view[category]++];
      const std::string& truth = dataset.categories[category];
      Iteration it;
      it.ask = result.qci + 1;
      it.view = v;
      it.category = truth;
      it.known_categories = n;
      StatusOr<std::string> answer = learner.Ask(v);
      if (!answer.ok()) {
        return answer.status().WithContext("asking view " + std::to_string(v));
      }
      it.answer = *std::move(answer);
      it.correct = it.answer == truth;
      if (!it.correct) {
        RETURN_IF_ERROR(learner.Correct(v, truth).WithContext(
            "correcting view " + std::to_string(v)));
        ++result.corrections;
        ++result.stored_views;
      } else {
        ++correct_answers;
      }
      ++result.qci;
      results.push_back(it.correct);
      window_correct += it.correct ? 1 : 0;
      if (static_cast<int>(results.size()) > window) {
        window_correct -=
            results[results.size() - 1 - static_cast<size_t>(window)] ? 1 : 0;
      }
      c = (c + 1) % known.size();
      ++k;
      const int in_window = std::min(k, window);
      const double s = static_cast<double>(window_correct) / in_window;
      it.protocol_accuracy = s;
      result.iterations.push_back(std::move(it));
      if (s > params.threshold) last_success = k;
      if (k >= n && s > params.threshold) {
        result.recorded_accuracies.push_back(s);
        break;
      }
      if (k > window && k - last_success >= params.breakpoint) {
        result.stop = StopReason::kBreakpoint;
        result.recorded_accuracies.push_back(s);
        stopped = true;
        break;
      }
    }
  }
  result.tlc = static_cast<int>(known.size());
  result.aic = static_cast<double>(result.stored_views) / result.tlc;
  result.gca =
      result.qci > 0 ? static_cast<double>(correct_answers) / result.qci : 0.0;
  double sum = 0;
  for (double a : result.recorded_accuracies) sum += a;
  result.apa =
      result.recorded_accuracies.empty()
          ? 0.0
          : sum / static_cast<double>(result.recorded_accuracies.size());
  return result;
}

MeanStd ComputeMeanStd(const std::vector<double>& values) {
  MeanStd m;
  if (values.empty()) return m;
  double sum = 0;
  for (double v : values) sum += v;
  m.mean = sum / static_cast<double>(values.size());
  if (values.size() > 1) {
    double ss = 0;
    for (double v : values) ss += (v - m.mean) * (v - m.mean);
    m.std = std::sqrt(ss / static_cast<double>(values.size() - 1));
  }
  return m;
}

ExperimentSummary Summarize(const std::vector<ExperimentResult>& results) {
  int probes_unknown = 0;
  ExperimentSummary s;
  s.runs = static_cast<int>(results.size());
  std::vector<double> qci, tlc, aic, gca, apa;
  for (const auto& r : results) {
    qci.push_back(r.qci);
    tlc.push_back(r.tlc);
    aic.push_back(r.aic);
    gca.push_back(r.gca);
    apa.push_back(r.apa);
    if (r.stop == StopReason::kLackOfData) ++s.lack_of_data;
    if (r.stop == StopReason::kBreakpoint) ++s.breakpoint;
    if (r.all_learned) ++s.all_learned;
    s.probes += r.probes;
    probes_unknown += r.probes_unknown;
  }
  s.qci = ComputeMeanStd(qci);
  s.tlc = ComputeMeanStd(tlc);
  s.aic = ComputeMeanStd(aic);
  s.gca = ComputeMeanStd(gca);
  s.apa = ComputeMeanStd(apa);
  s.probe_unknown_rate =
      s.probes > 0 ? static_cast<double>(probes_unknown) / s.probes : 0.0;
  return s;
}

}  // namespace engram::eval
