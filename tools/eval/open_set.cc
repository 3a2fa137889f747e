#include "tools/eval/open_set.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "common/random.h"
#include "tools/eval/report.h"

namespace engram::eval {
namespace {

using nlohmann::json;

std::string Fixed(double v, int digits) { return FormatFixed(v, digits); }

constexpr double kAsAnswered = std::numeric_limits<double>::quiet_NaN();

double Ratio(size_t a, size_t b) {
  return b == 0 ? 0.0 : static_cast<double>(a) / static_cast<double>(b);
}

double Novelty(const models::CategoryAnswer& a, models::CategoryRule rule) {
  return rule == models::CategoryRule::kNearestView ? a.nearest_view_ratio
                                                    : -a.likelihood_z;
}

// Whether a query would be answered known at `threshold` (NaN: as it was
// answered).
bool KnownAt(const OpenSetQuery& q, models::CategoryRule rule,
             double threshold) {
  if (std::isnan(threshold)) return q.answer.known;
  return rule == models::CategoryRule::kNone || q.novelty <= threshold;
}

// The figures of one result at one threshold.
struct Operating {
  double unknown_on_untaught = 0;  // untaught answered Unknown
  double open_accuracy = 0;        // taught: known and correct
  double closed_accuracy = 0;      // taught: nearest correct
  size_t taught = 0, untaught = 0;
};

Operating At(const OpenSetResult& r, double threshold) {
  Operating o;
  size_t unknown = 0, open_right = 0, closed_right = 0;
  for (const OpenSetQuery& q : r.queries) {
    const bool known = KnownAt(q, r.params.rule, threshold);
    if (q.taught) {
      ++o.taught;
      const bool correct = q.answer.nearest == q.truth;
      closed_right += correct ? 1 : 0;
      open_right += correct && known ? 1 : 0;
    } else {
      ++o.untaught;
      unknown += known ? 0 : 1;
    }
  }
  o.unknown_on_untaught = Ratio(unknown, o.untaught);
  o.open_accuracy = Ratio(open_right, o.taught);
  o.closed_accuracy = Ratio(closed_right, o.taught);
  return o;
}

struct Summary {
  double auroc = 0, ece = 0, confidence_auroc = 0;
  Operating at;
  MeanStd auroc_splits, unknown_splits, drop_splits;
};

Summary Summarize(const OpenSetResult& r) {
  Summary s;
  std::vector<double> novelty, confidence;
  std::vector<bool> untaught, right;
  std::map<int, std::vector<const OpenSetQuery*>> by_split;
  for (const OpenSetQuery& q : r.queries) {
    novelty.push_back(q.novelty);
    untaught.push_back(!q.taught);
    confidence.push_back(q.answer.confidence);
    right.push_back(q.right);
    by_split[q.split].push_back(&q);
  }
  s.auroc = Auroc(novelty, untaught);
  Reliability(confidence, right, &s.ece);
  s.confidence_auroc = Auroc(confidence, right);
  s.at = At(r, kAsAnswered);
  std::vector<double> aurocs, unknowns, drops;
  for (const auto& [split, qs] : by_split) {
    OpenSetResult one;
    one.params = r.params;
    std::vector<double> n;
    std::vector<bool> u;
    for (const OpenSetQuery* q : qs) {
      one.queries.push_back(*q);
      n.push_back(q->novelty);
      u.push_back(!q->taught);
    }
    aurocs.push_back(Auroc(n, u));
    const Operating o = At(one, kAsAnswered);
    unknowns.push_back(o.unknown_on_untaught);
    drops.push_back(o.closed_accuracy - o.open_accuracy);
  }
  s.auroc_splits = ComputeMeanStd(aurocs);
  s.unknown_splits = ComputeMeanStd(unknowns);
  s.drop_splits = ComputeMeanStd(drops);
  return s;
}

}  // namespace

double Auroc(const std::vector<double>& score,
             const std::vector<bool>& positive) {
  std::vector<std::pair<double, bool>> v;
  size_t pos = 0;
  for (size_t i = 0; i < score.size(); ++i) {
    v.push_back({score[i], positive[i]});
    pos += positive[i] ? 1 : 0;
  }
  const size_t neg = v.size() - pos;
  if (pos == 0 || neg == 0) return 0.5;
  std::sort(v.begin(), v.end());
  // Mann-Whitney U with mid-ranks for ties.
  double rank_sum = 0.0;
  for (size_t i = 0; i < v.size();) {
    size_t j = i;
    while (j < v.size() && v[j].first == v[i].first) ++j;
    const double mid = 0.5 * static_cast<double>(i + 1 + j);
    for (size_t k = i; k < j; ++k) {
      if (v[k].second) rank_sum += mid;
    }
    i = j;
  }
  const double p = static_cast<double>(pos);
  const double u = rank_sum - p * (p + 1) / 2.0;
  return u / (static_cast<double>(pos) * static_cast<double>(neg));
}

std::vector<ReliabilityBin> Reliability(const std::vector<double>& confidence,
                                        const std::vector<bool>& right,
                                        double* ece) {
  std::vector<ReliabilityBin> bins(10);
  for (size_t b = 0; b < bins.size(); ++b) {
    bins[b].lower = static_cast<double>(b) / 10.0;
    bins[b].upper = static_cast<double>(b + 1) / 10.0;
  }
  for (size_t i = 0; i < confidence.size(); ++i) {
    const size_t b = std::min<size_t>(
        9, static_cast<size_t>(std::max(0.0, confidence[i]) * 10.0));
    bins[b].count += 1;
    bins[b].mean_confidence += confidence[i];
    bins[b].accuracy += right[i] ? 1.0 : 0.0;
  }
  double error = 0.0;
  for (ReliabilityBin& bin : bins) {
    if (bin.count == 0) continue;
    bin.mean_confidence /= static_cast<double>(bin.count);
    bin.accuracy /= static_cast<double>(bin.count);
    error += static_cast<double>(bin.count) *
             std::abs(bin.accuracy - bin.mean_confidence);
  }
  if (ece != nullptr) {
    *ece = confidence.empty() ? 0.0
                              : error / static_cast<double>(confidence.size());
  }
  return bins;
}

StatusOr<OpenSetResult> RunOpenSetStudy(
    const TeacherDataset& dataset, const std::vector<std::string>& instance_of,
    const LearnerSpec& learner, const FeatureStore& shape,
    const FeatureStore* colour, const OpenSetParams& params) {
  if (learner.nearest_neighbour) {
    return InvalidArgumentError("the open-set study needs an nb learner");
  }
  if (dataset.categories.size() < 2) {
    return InvalidArgumentError("the open-set study needs 2 categories");
  }
  if (!(params.taught_fraction > 0 && params.taught_fraction < 1) ||
      params.splits < 1 || params.teach_views < 0 || params.test_views < 1 ||
      !(params.test_instance_fraction > 0 &&
        params.test_instance_fraction < 1)) {
    return InvalidArgumentError(
        "open set: splits >= 1, taught fraction and test instance fraction "
        "in (0, 1), teach views >= 0, test views >= 1");
  }
  OpenSetResult result;
  result.learner = learner.name;
  result.params = params;
  const size_t n = dataset.categories.size();
  size_t teachable = 0;
  for (const auto& v : dataset.views) teachable += v.size() >= 2 ? 1 : 0;
  if (teachable == 0) {
    return InvalidArgumentError(
        "the open-set study needs a category with 2 views");
  }
  const size_t taught_count = std::min(
      teachable,
      std::clamp<size_t>(static_cast<size_t>(std::lround(
                             params.taught_fraction * static_cast<double>(n))),
                         1, n - 1));
  for (int split = 0; split < params.splits; ++split) {
    Rng rng(params.seed * 1000003 + static_cast<uint64_t>(split));
    std::vector<size_t> order(n);
    for (size_t c = 0; c < n; ++c) order[c] = c;
    rng.Shuffle(order);
    // A category of one view can only be asked about, never taught.
    std::stable_partition(order.begin(), order.end(), [&](size_t c) {
      return dataset.views[c].size() >= 2;
    });
    LearnerSpec spec = learner;
    spec.rule = params.rule;
    spec.threshold = params.threshold;
    spec.decide_by_confidence = params.decide_by_confidence;
    auto nb = MakeLearner(spec, shape, colour);
    auto* model = static_cast<NaiveBayesLearner*>(nb.get());
    std::vector<std::pair<ViewId, size_t>> questions;  // view, category
    std::vector<bool> question_taught;
    for (size_t rank = 0; rank < n; ++rank) {
      const size_t c = order[rank];
      const bool taught = rank < taught_count;
      std::vector<ViewId> views = dataset.views[c];
      rng.Shuffle(views);
      std::vector<ViewId> teach, ask;
      if (taught) {
        // Instances are split between teaching and questions; a category
        // of one instance (the real views) has its views split instead.
        auto key = [&](ViewId v) { return instance_of[v]; };
        std::vector<std::string> instances;
        for (ViewId v : views) instances.push_back(key(v));
        std::sort(instances.begin(), instances.end());
        instances.erase(std::unique(instances.begin(), instances.end()),
                        instances.end());
        const bool split_views = instances.size() < 2;
        if (split_views) {
          instances.clear();
          for (ViewId v : views) instances.push_back(std::to_string(v));
        }
        rng.Shuffle(instances);
        const size_t held = std::clamp<size_t>(
            static_cast<size_t>(
                std::lround(params.test_instance_fraction *
                            static_cast<double>(instances.size()))),
            1, instances.size() - 1);
        const std::set<std::string> test_instances(instances.begin(),
                                                   instances.begin() + held);
        for (ViewId v : views) {
          const std::string k = split_views ? std::to_string(v) : key(v);
          (test_instances.count(k) ? ask : teach).push_back(v);
        }
        if (params.teach_views > 0 &&
            teach.size() > static_cast<size_t>(params.teach_views)) {
          teach.resize(static_cast<size_t>(params.teach_views));
        }
        for (ViewId v : teach) {
          RETURN_IF_ERROR(nb->Teach(v, dataset.categories[c]));
        }
      } else {
        ask = views;
      }
      if (ask.size() > static_cast<size_t>(params.test_views)) {
        ask.resize(static_cast<size_t>(params.test_views));
      }
      for (ViewId v : ask) {
        questions.push_back({v, c});
        question_taught.push_back(taught);
      }
    }
    for (size_t i = 0; i < questions.size(); ++i) {
      ASSIGN_OR_RETURN(models::CategoryAnswer a,
                       model->Answer(questions[i].first));
      OpenSetQuery q;
      q.split = split;
      q.view = questions[i].first;
      q.truth = dataset.categories[questions[i].second];
      q.taught = question_taught[i];
      q.novelty = Novelty(a, params.rule);
      q.right = q.taught ? (a.known && a.category == q.truth) : !a.known;
      q.answer = std::move(a);
      result.queries.push_back(std::move(q));
    }
  }
  return result;
}

std::string OpenSetMarkdown(const std::vector<OpenSetResult>& results) {
  std::ostringstream md;
  md << "| learner | rule | decision | AUROC known/unknown | untaught answered "
        "Unknown | taught accuracy (closed set) | taught accuracy (open set) "
        "| drop | ECE | AUROC confidence | queries |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const OpenSetResult& r : results) {
    const Summary s = Summarize(r);
    md << "| " << r.learner << " | " << models::CategoryRuleName(r.params.rule)
       << " | "
       << (r.params.decide_by_confidence
               ? std::string("confidence")
               : "threshold " + Fixed(r.params.threshold, 2))
       << " | " << Fixed(s.auroc, 3) << " (" << Fixed(s.auroc_splits.mean, 3)
       << " ± " << Fixed(s.auroc_splits.std, 3) << ") | "
       << Fixed(s.at.unknown_on_untaught, 3) << " | "
       << Fixed(s.at.closed_accuracy, 3) << " | "
       << Fixed(s.at.open_accuracy, 3) << " | "
       << Fixed(s.at.closed_accuracy - s.at.open_accuracy, 3) << " | "
       << Fixed(s.ece, 3) << " | " << Fixed(s.confidence_auroc, 3) << " | "
       << s.at.taught << " + " << s.at.untaught << " |\n";
  }
  // The operating points a threshold would give, for choosing it.
  for (const OpenSetResult& r : results) {
    if (r.params.rule == models::CategoryRule::kNone) continue;
    md << "\n"
       << r.learner << ", " << models::CategoryRuleName(r.params.rule)
       << ": threshold sweep\n\n| threshold | untaught Unknown | taught "
          "accuracy | drop |\n|---|---|---|---|\n";
    std::vector<double> thresholds;
    if (r.params.rule == models::CategoryRule::kNearestView) {
      for (double t = 1.0; t <= 4.01; t += 0.25) thresholds.push_back(t);
    } else {
      for (double t = 0.0; t <= 8.01; t += 0.5) thresholds.push_back(t);
    }
    for (double t : thresholds) {
      const Operating o = At(r, t);
      md << "| " << Fixed(t, 2) << " | " << Fixed(o.unknown_on_untaught, 3)
         << " | " << Fixed(o.open_accuracy, 3) << " | "
         << Fixed(o.closed_accuracy - o.open_accuracy, 3) << " |\n";
    }
  }
  return md.str();
}

std::string OpenSetJson(const std::vector<OpenSetResult>& results) {
  json out = json::array();
  for (const OpenSetResult& r : results) {
    const Summary s = Summarize(r);
    json j;
    j["learner"] = r.learner;
    j["rule"] = std::string(models::CategoryRuleName(r.params.rule));
    j["threshold"] = r.params.threshold;
    j["decide_by_confidence"] = r.params.decide_by_confidence;
    j["splits"] = r.params.splits;
    j["teach_views"] = r.params.teach_views;
    j["auroc"] = s.auroc;
    j["auroc_split_mean"] = s.auroc_splits.mean;
    j["auroc_split_std"] = s.auroc_splits.std;
    j["unknown_on_untaught"] = s.at.unknown_on_untaught;
    j["closed_accuracy"] = s.at.closed_accuracy;
    j["open_accuracy"] = s.at.open_accuracy;
    j["ece"] = s.ece;
    j["confidence_auroc"] = s.confidence_auroc;
    j["taught_queries"] = s.at.taught;
    j["untaught_queries"] = s.at.untaught;
    json bins = json::array();
    std::vector<double> c;
    std::vector<bool> right;
    for (const OpenSetQuery& q : r.queries) {
      c.push_back(q.answer.confidence);
      right.push_back(q.right);
    }
    for (const ReliabilityBin& b : Reliability(c, right, nullptr)) {
      bins.push_back({{"lower", b.lower},
                      {"upper", b.upper},
                      {"count", b.count},
                      {"confidence", b.mean_confidence},
                      {"accuracy", b.accuracy}});
    }
    j["reliability"] = bins;
    out.push_back(j);
  }
  return out.dump(2) + "\n";
}

std::string OpenSetRocSvg(const std::vector<OpenSetResult>& results,
                          const std::string& title) {
  std::vector<PlotSeries> series;
  for (const OpenSetResult& r : results) {
    if (r.params.rule == models::CategoryRule::kNone) continue;
    std::vector<std::pair<double, bool>> v;
    size_t pos = 0;
    for (const OpenSetQuery& q : r.queries) {
      v.push_back({q.novelty, !q.taught});
      pos += q.taught ? 0 : 1;
    }
    const size_t neg = v.size() - pos;
    if (pos == 0 || neg == 0) continue;
    std::sort(v.begin(), v.end(),
              [](const auto& a, const auto& b) { return a.first > b.first; });
    PlotSeries s;
    s.name = r.learner + " " +
             std::string(models::CategoryRuleName(r.params.rule)) + " (AUROC " +
             Fixed(Summarize(r).auroc, 3) + ")";
    size_t tp = 0, fp = 0;
    s.points.push_back({0, 0});
    for (const auto& [score, untaught] : v) {
      (untaught ? tp : fp) += 1;
      s.points.push_back({Ratio(fp, neg), Ratio(tp, pos)});
    }
    series.push_back(std::move(s));
  }
  return XyPlotSvg(series, title,
                   "taught objects answered Unknown (false positive rate)",
                   "untaught objects answered Unknown", true);
}

std::string OpenSetReliabilitySvg(const OpenSetResult& r,
                                  const std::string& title) {
  std::vector<double> c;
  std::vector<bool> right;
  for (const OpenSetQuery& q : r.queries) {
    c.push_back(q.answer.confidence);
    right.push_back(q.right);
  }
  double ece = 0;
  PlotSeries s;
  for (const ReliabilityBin& b : Reliability(c, right, &ece)) {
    if (b.count > 0) s.points.push_back({b.mean_confidence, b.accuracy});
  }
  s.name = r.learner + " (ECE " + Fixed(ece, 3) + ")";
  s.markers = true;
  return XyPlotSvg({s}, title, "confidence", "fraction of answers right", true);
}

}  // namespace engram::eval
