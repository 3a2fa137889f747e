#include "models/category_recognizer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace engram::models {
namespace {

// The curves in use until the replayed answers can fit their own: the fits
// of the open-set study on generated data (docs/evaluation.md).
constexpr std::array<double, kCurveTerms> kDefaultKnownCurve = {1.2, -1.0,
                                                                40.0};
constexpr std::array<double, kCurveTerms> kDefaultUnknownCurve = {-3.0, 1.5,
                                                                  -20.0};
// A category's spread and its in-sample optimism until some category has
// two views to measure them.
constexpr double kDefaultSpread = 0.02;
constexpr double kDefaultOptimism = 0.01;
// Views a nearest-view distance is taken over, per category.
constexpr size_t kNearestSample = 256;
using Curve = std::array<double, kCurveTerms>;
// Replayed answers needed, of each outcome, to fit a curve.
constexpr size_t kMinExamplesPerOutcome = 5;
// z and the margin are clipped before the curves, so that an extreme
// answer does not dominate a fit.
constexpr double kZLimit = 25.0;
constexpr double kMarginLimit = 0.25;

double Sigmoid(double t) { return 1.0 / (1.0 + std::exp(-t)); }

// Indices 0..n-1 evenly spaced, at most `limit` of them.
std::vector<size_t> EvenSample(size_t n, size_t limit) {
  std::vector<size_t> out;
  const size_t m = std::min(n, limit);
  out.reserve(m);
  for (size_t j = 0; j < m; ++j) out.push_back(j * n / m);
  return out;
}

// Logistic regression by Newton's method with a small ridge: deterministic,
// a few features, at most a few thousand examples.
template <size_t D>
std::array<double, D> FitLogistic(const std::vector<std::array<double, D>>& x,
                                  const std::vector<int>& y,
                                  std::array<double, D> w) {
  constexpr double kRidge = 1e-2;
  for (int iteration = 0; iteration < 25; ++iteration) {
    std::array<double, D> g{};
    std::array<std::array<double, D>, D> h{};
    for (size_t a = 0; a < D; ++a) {
      g[a] = kRidge * w[a];
      h[a][a] = kRidge;
    }
    for (size_t i = 0; i < x.size(); ++i) {
      double t = 0.0;
      for (size_t a = 0; a < D; ++a) t += w[a] * x[i][a];
      const double p = Sigmoid(t);
      const double r = p * (1.0 - p);
      for (size_t a = 0; a < D; ++a) {
        g[a] += (p - y[i]) * x[i][a];
        for (size_t b = 0; b < D; ++b) h[a][b] += r * x[i][a] * x[i][b];
      }
    }
    // Solve h d = g by Gaussian elimination with partial pivoting.
    std::array<double, D> d = g;
    for (size_t c = 0; c < D; ++c) {
      size_t pivot = c;
      for (size_t r = c + 1; r < D; ++r) {
        if (std::abs(h[r][c]) > std::abs(h[pivot][c])) pivot = r;
      }
      std::swap(h[c], h[pivot]);
      std::swap(d[c], d[pivot]);
      if (std::abs(h[c][c]) < 1e-300) return w;
      for (size_t r = c + 1; r < D; ++r) {
        const double f = h[r][c] / h[c][c];
        for (size_t k = c; k < D; ++k) h[r][k] -= f * h[c][k];
        d[r] -= f * d[c];
      }
    }
    for (size_t c = D; c-- > 0;) {
      for (size_t k = c + 1; k < D; ++k) d[c] -= h[c][k] * d[k];
      d[c] /= h[c][c];
    }
    double step = 0.0;
    for (size_t a = 0; a < D; ++a) step = std::max(step, std::abs(d[a]));
    // A damped step: a separable set would otherwise run off to infinity.
    const double scale = step > 5.0 ? 5.0 / step : 1.0;
    for (size_t a = 0; a < D; ++a) w[a] -= scale * d[a];
    if (!std::isfinite(step)) return w;
    if (step < 1e-9) break;
  }
  return w;
}

}  // namespace

std::string_view CategoryRuleName(CategoryRule rule) {
  switch (rule) {
    case CategoryRule::kRelativeLikelihood:
      return "relative_likelihood";
    case CategoryRule::kNearestView:
      return "nearest_view";
    case CategoryRule::kNone:
      return "none";
  }
  return "unknown";
}

StatusOr<CategoryRule> ParseCategoryRule(std::string_view name) {
  for (CategoryRule rule : {CategoryRule::kRelativeLikelihood,
                            CategoryRule::kNearestView, CategoryRule::kNone}) {
    if (name == CategoryRuleName(rule)) return rule;
  }
  return InvalidArgumentError(
      "unknown rule must be relative_likelihood, nearest_view or none, not '" +
      std::string(name) + "'");
}

Status ValidateParams(const RecognizerParams& p) {
  RETURN_IF_ERROR(ValidateParams(p.shape));
  if (!(p.colour_mass >= 0.0) || !std::isfinite(p.colour_mass)) {
    return InvalidArgumentError("colour_mass must be finite and >= 0");
  }
  if (!std::isfinite(p.unknown_threshold)) {
    return InvalidArgumentError("unknown_threshold must be finite");
  }
  if (!(p.shrinkage_views >= 0.0) || !std::isfinite(p.shrinkage_views)) {
    return InvalidArgumentError("shrinkage_views must be finite and >= 0");
  }
  if (p.own_view_sample < 2) {
    return InvalidArgumentError("own_view_sample must be at least 2");
  }
  if (p.calibration_sample < 2) {
    return InvalidArgumentError("calibration_sample must be at least 2");
  }
  return OkStatus();
}

CategoryRecognizer::CategoryRecognizer(RecognizerParams params)
    : params_(std::move(params)),
      shape_(params_.shape),
      colour_(CategoryModelParams{
          CountMode::kScaledMass,
          params_.colour_mass > 0.0 ? params_.colour_mass : 1.0}) {
  KS_CHECK(ValidateParams(params_).ok())
      << "invalid RecognizerParams: " << ValidateParams(params_).ToString();
  calibration_.known = kDefaultKnownCurve;
  calibration_.unknown = kDefaultUnknownCurve;
}

Status CategoryRecognizer::Teach(const std::string& category,
                                 const ViewFeatures& view) {
  const bool use_colour = params_.colour_mass > 0.0 && !view.colour.empty();
  if (use_colour && colour_length_ != 0 &&
      view.colour.size() != colour_length_) {
    return InvalidArgumentError(
        "colour histogram has " + std::to_string(view.colour.size()) +
        " values, the model's have " + std::to_string(colour_length_));
  }
  if (use_colour) {
    // Checked before the shape model changes, so that a bad colour
    // histogram changes nothing.
    RETURN_IF_ERROR(colour_.Contribution(view.colour, 1).status());
  }
  RETURN_IF_ERROR(shape_.Teach(category, view.shape, view.points_used));
  ViewFeatures kept = view;
  if (use_colour) {
    KS_CHECK(colour_.Teach(category, view.colour, 1).ok());
    colour_length_ = view.colour.size();
  } else {
    kept.colour.clear();
  }
  views_of_[category].push_back(views_.size());
  views_.push_back(std::move(kept));
  view_category_.push_back(category);
  stats_[category].fresh = false;
  lazy_->stale.store(true, std::memory_order_release);
  return OkStatus();
}

Status CategoryRecognizer::Forget(const std::string& category) {
  RETURN_IF_ERROR(shape_.Forget(category));
  if (colour_.ViewCount(category) > 0) {
    KS_CHECK(colour_.Forget(category).ok());
  }
  std::vector<ViewFeatures> views;
  std::vector<std::string> names;
  for (size_t i = 0; i < views_.size(); ++i) {
    if (view_category_[i] == category) continue;
    views.push_back(std::move(views_[i]));
    names.push_back(std::move(view_category_[i]));
  }
  views_ = std::move(views);
  view_category_ = std::move(names);
  views_of_.clear();
  for (size_t i = 0; i < view_category_.size(); ++i) {
    views_of_[view_category_[i]].push_back(i);
  }
  stats_.erase(category);
  lazy_->stale.store(true, std::memory_order_release);
  if (colour_.TotalViews() == 0) colour_length_ = 0;
  return OkStatus();
}

void CategoryRecognizer::Contributions(size_t i, std::vector<double>& shape,
                                       std::vector<double>& colour) const {
  const ViewFeatures& v = views_[i];
  shape = *shape_.Contribution(v.shape, v.points_used);
  colour.clear();
  if (!v.colour.empty()) colour = *colour_.Contribution(v.colour, 1);
}

double CategoryRecognizer::LeaveOneOut(size_t i, double& mass) const {
  std::vector<double> shape, colour;
  Contributions(i, shape, colour);
  const std::string& k = view_category_[i];
  double ll = shape_.LeaveOutLogLikelihood(k, shape, shape);
  mass = 0.0;
  for (double x : shape) mass += x;
  if (!colour.empty()) {
    if (colour_.ViewCount(k) > 1) {
      ll += colour_.LeaveOutLogLikelihood(k, colour, colour);
    } else {
      ll += params_.colour_mass *
            std::log(1.0 / static_cast<double>(colour_length_));
    }
    mass += params_.colour_mass;
  }
  return ll;
}

double CategoryRecognizer::Distance(const ViewFeatures& q, size_t i) const {
  const ViewFeatures& v = views_[i];
  double d = 0.0;
  for (size_t j = 0; j < q.shape.size() && j < v.shape.size(); ++j) {
    d += std::abs(static_cast<double>(q.shape[j]) - v.shape[j]);
  }
  if (!q.colour.empty() && q.colour.size() == v.colour.size()) {
    // The shape histogram sums to 3, the colour one to 1: colour counts as
    // its share of the joint mass.
    const double w =
        3.0 * params_.colour_mass / (3.0 * params_.shape.scaled_mass);
    double c = 0.0;
    for (size_t j = 0; j < q.colour.size(); ++j) {
      c += std::abs(static_cast<double>(q.colour[j]) - v.colour[j]);
    }
    d += w * c;
  }
  return d;
}

std::vector<size_t> CategoryRecognizer::NearestSet(
    const std::string& category) const {
  const std::vector<size_t>& idx = views_of_.at(category);
  std::vector<size_t> out;
  for (size_t j : EvenSample(idx.size(), kNearestSample)) out.push_back(idx[j]);
  return out;
}

void CategoryRecognizer::RefreshOwnStats(const std::string& category) const {
  OwnStats& st = stats_[category];
  const std::vector<size_t>& idx = views_of_.at(category);
  st = OwnStats{};
  st.fresh = true;
  if (idx.size() < 2) return;
  const std::vector<size_t> sample =
      EvenSample(idx.size(), params_.own_view_sample);
  std::vector<double> s;
  double in_sample = 0.0;
  for (size_t j : sample) {
    double mass = 0.0;
    const double ll = LeaveOneOut(idx[j], mass);
    s.push_back(ll / mass);
    std::vector<double> shape, colour;
    Contributions(idx[j], shape, colour);
    double own = shape_.LeaveOutLogLikelihood(
        category, shape, std::vector<double>(shape.size(), 0.0));
    if (!colour.empty()) {
      own += colour_.LeaveOutLogLikelihood(
          category, colour, std::vector<double>(colour.size(), 0.0));
    }
    in_sample += own / mass;
  }
  double mean = 0.0;
  for (double x : s) mean += x;
  mean /= static_cast<double>(s.size());
  double var = 0.0;
  for (double x : s) var += (x - mean) * (x - mean);
  var /= static_cast<double>(s.size() - 1);
  st.mean = mean;
  st.variance = var;
  st.in_sample_gap = in_sample / static_cast<double>(s.size()) - mean;
  st.samples = s.size();
  if (params_.rule == CategoryRule::kNearestView) {
    std::vector<double> nearest;
    for (size_t j : sample) {
      double best = std::numeric_limits<double>::infinity();
      for (size_t other : NearestSet(category)) {
        if (other == idx[j]) continue;
        best = std::min(best, Distance(views_[idx[j]], other));
      }
      nearest.push_back(best);
    }
    std::nth_element(nearest.begin(), nearest.begin() + nearest.size() / 2,
                     nearest.end());
    st.nearest_median = nearest[nearest.size() / 2];
  }
}

double CategoryRecognizer::PooledSpread() const {
  double sum = 0.0, weight = 0.0;
  for (const auto& [name, st] : stats_) {
    if (st.samples < 2) continue;
    sum += st.variance * static_cast<double>(st.samples - 1);
    weight += static_cast<double>(st.samples - 1);
  }
  return weight > 0.0 ? std::sqrt(sum / weight) : kDefaultSpread;
}

void CategoryRecognizer::Judge(const ViewFeatures& v, const std::string& w,
                               double s, size_t exclude_view,
                               CategoryAnswer& a) const {
  const double pooled = PooledSpread();
  auto it = stats_.find(w);
  double mean;
  double n = 0.0;
  double variance = 0.0;
  if (it != stats_.end() && it->second.samples >= 2) {
    mean = it->second.mean;
    n = static_cast<double>(it->second.samples);
    variance = it->second.variance;
  } else {
    // One view: its in-sample likelihood, less the optimism that leaving a
    // view out removes in the categories that have several.
    const size_t only = views_of_.at(w).front();
    std::vector<double> shape, colour;
    Contributions(only, shape, colour);
    const std::vector<double> none(shape.size(), 0.0);
    double ll = shape_.LeaveOutLogLikelihood(w, shape, none);
    double mass = 0.0;
    for (double x : shape) mass += x;
    if (!colour.empty()) {
      ll += colour_.LeaveOutLogLikelihood(
          w, colour, std::vector<double>(colour.size(), 0.0));
      mass += params_.colour_mass;
    }
    double optimism = 0.0, count = 0.0;
    for (const auto& [name, st] : stats_) {
      if (st.samples < 2) continue;
      optimism += st.in_sample_gap;
      count += 1.0;
    }
    mean = ll / mass - (count > 0.0 ? optimism / count : kDefaultOptimism);
  }
  const double k0 = params_.shrinkage_views;
  const double sd =
      std::sqrt((n * variance + k0 * pooled * pooled) / std::max(n + k0, 1e-9));
  a.likelihood_z = (s - mean) / std::max(sd, 1e-12);
  a.likelihood = s;
  if (params_.rule == CategoryRule::kNearestView) {
    double best = std::numeric_limits<double>::infinity();
    for (size_t i : NearestSet(w)) {
      if (i == exclude_view) continue;
      best = std::min(best, Distance(v, i));
    }
    double scale = it != stats_.end() ? it->second.nearest_median : 0.0;
    if (!(scale > 0.0)) {
      double sum = 0.0, count = 0.0;
      for (const auto& [name, st] : stats_) {
        if (st.nearest_median > 0.0) {
          sum += st.nearest_median;
          count += 1.0;
        }
      }
      scale = count > 0.0 ? sum / count : 0.0;
    }
    // With no category of two views there is no spread to measure novelty
    // by: every view counts as typical (1) and is answered known.
    a.nearest_view_ratio =
        std::isfinite(best) && scale > 0.0 ? best / scale : 1.0;
    a.nearest_view_distance = std::isfinite(best) ? best : 0.0;
  }
  a.novelty = params_.rule == CategoryRule::kNearestView ? a.nearest_view_ratio
                                                         : -a.likelihood_z;
  switch (params_.rule) {
    case CategoryRule::kRelativeLikelihood:
      a.known = a.likelihood_z >= -params_.unknown_threshold;
      break;
    case CategoryRule::kNearestView:
      a.known = a.nearest_view_ratio <= params_.unknown_threshold;
      break;
    case CategoryRule::kNone:
      a.known = true;
      break;
  }
}

static std::array<double, kCurveTerms> CurveTerms(const CategoryAnswer& a) {
  return {1.0, std::clamp(a.novelty, -kZLimit, kZLimit),
          std::clamp(a.margin, 0.0, kMarginLimit)};
}

double CategoryRecognizer::Confidence(bool known,
                                      const CategoryAnswer& a) const {
  const std::array<double, kCurveTerms> x = CurveTerms(a);
  const auto& w = known ? calibration_.known : calibration_.unknown;
  double t = 0.0;
  for (size_t i = 0; i < kCurveTerms; ++i) t += w[i] * x[i];
  return Sigmoid(t);
}

StatusOr<CategoryRecognizer::Scored> CategoryRecognizer::Score(
    const ViewFeatures& v) const {
  Scored out;
  ASSIGN_OR_RETURN(out.shape, shape_.Classify(v.shape, v.points_used));
  const Classification& shape = out.shape;
  ASSIGN_OR_RETURN(std::vector<double> x,
                   shape_.Contribution(v.shape, v.points_used));
  for (double m : x) out.mass += m;
  const double log_total = std::log(static_cast<double>(shape_.TotalViews()));
  std::map<std::string, double, std::less<>> colour_ll;
  const bool use_colour =
      params_.colour_mass > 0.0 && !v.colour.empty() && colour_length_ != 0;
  if (use_colour) {
    if (v.colour.size() != colour_length_) {
      return InvalidArgumentError(
          "colour histogram has " + std::to_string(v.colour.size()) +
          " values, the model's have " + std::to_string(colour_length_));
    }
    ASSIGN_OR_RETURN(Classification colour, colour_.Classify(v.colour, 1));
    const double colour_total =
        std::log(static_cast<double>(colour_.TotalViews()));
    for (const CategoryScore& c : colour.scores) {
      colour_ll[c.category] =
          c.log_likelihood -
          (std::log(static_cast<double>(colour_.ViewCount(c.category))) -
           colour_total);
    }
    out.mass += params_.colour_mass;
    out.colour_used = true;
  }
  const double uniform_colour =
      use_colour ? params_.colour_mass *
                       std::log(1.0 / static_cast<double>(colour_length_))
                 : 0.0;
  for (const CategoryScore& c : shape.scores) {
    double ll = c.log_likelihood -
                (std::log(static_cast<double>(shape_.ViewCount(c.category))) -
                 log_total);
    if (use_colour) {
      auto it = colour_ll.find(c.category);
      ll += it != colour_ll.end() ? it->second : uniform_colour;
    }
    out.names.push_back(c.category);
    out.data_ll.push_back(ll);
  }
  return out;
}

StatusOr<CategoryAnswer> CategoryRecognizer::Classify(
    const ViewFeatures& view) const {
  if (params_.rule != CategoryRule::kNone) UpdateCalibration();
  ASSIGN_OR_RETURN(Scored scored, Score(view));
  CategoryAnswer a;
  const double log_total = std::log(static_cast<double>(shape_.TotalViews()));
  if (!scored.colour_used) {
    // Shape alone: the model's own scores, bit for bit.
    a.scores = scored.shape.scores;
  }
  for (size_t k = 0; k < scored.names.size() && scored.colour_used; ++k) {
    const double prior =
        std::log(static_cast<double>(shape_.ViewCount(scored.names[k]))) -
        log_total;
    a.scores.push_back({scored.names[k], 0.0, prior + scored.data_ll[k]});
  }
  std::sort(a.scores.begin(), a.scores.end(),
            [](const CategoryScore& x, const CategoryScore& y) {
              if (x.log_likelihood != y.log_likelihood) {
                return x.log_likelihood > y.log_likelihood;
              }
              return x.category < y.category;
            });
  const double best = a.scores.front().log_likelihood;
  if (scored.colour_used) {
    double sum = 0.0;
    for (const CategoryScore& c : a.scores) {
      sum += std::exp(c.log_likelihood - best);
    }
    for (CategoryScore& c : a.scores) {
      c.posterior = std::exp(c.log_likelihood - best) / sum;
    }
  }
  a.nearest = a.scores.front().category;
  a.margin = a.scores.size() > 1
                 ? (best - a.scores[1].log_likelihood) / scored.mass
                 : kMarginLimit;
  const size_t w = static_cast<size_t>(
      std::find(scored.names.begin(), scored.names.end(), a.nearest) -
      scored.names.begin());
  Judge(view, a.nearest, scored.data_ll[w] / scored.mass,
        std::numeric_limits<size_t>::max(), a);
  if (params_.decide_by_confidence && params_.rule != CategoryRule::kNone) {
    // The answer more likely to be right.
    a.known = Confidence(true, a) >= Confidence(false, a);
  }
  a.category = a.known ? a.nearest : kUnknownCategory;
  a.confidence = Confidence(a.known, a);
  return a;
}

void CategoryRecognizer::UpdateCalibration() const {
  if (!lazy_->stale.load(std::memory_order_acquire)) return;
  std::lock_guard<std::mutex> lock(lazy_->mu);
  if (!lazy_->stale.load(std::memory_order_relaxed)) return;
  for (auto& [name, st] : stats_) {
    if (!st.fresh) RefreshOwnStats(name);
  }
  // Refitted after every change, so that the curves are a function of what
  // is taught now and not of when past refits ran: a restarted server, or
  // another replica, answers the same.
  FitCalibration();
  lazy_->stale.store(false, std::memory_order_release);
}

void CategoryRecognizer::FitCalibration() const {
  calibration_.fitted_views = TotalViews();
  calibration_.fitted_categories = stats_.size();
  std::vector<std::array<double, kCurveTerms>> terms;
  std::vector<int> known_y;
  std::vector<int> unknown_y;
  const double total = static_cast<double>(TotalViews());
  for (size_t i : EvenSample(views_.size(), params_.calibration_sample)) {
    const std::string& own = view_category_[i];
    StatusOr<Scored> scored = Score(views_[i]);
    if (!scored.ok()) continue;
    const Scored& sc = *scored;
    double own_mass = 0.0;
    const double own_ll = LeaveOneOut(i, own_mass);
    const double own_views = static_cast<double>(ViewCount(own));
    // Once with the view left out, once with its category left out.
    for (int pass = 0; pass < 2; ++pass) {
      const bool left_out_category = pass == 1;
      if (!left_out_category && own_views < 2) continue;
      if (left_out_category && sc.names.size() < 2) continue;
      const double n_rest = left_out_category ? total - own_views : total - 1.0;
      double best = -std::numeric_limits<double>::infinity();
      double second = best;
      size_t winner = 0;
      for (size_t c = 0; c < sc.names.size(); ++c) {
        const bool is_own = sc.names[c] == own;
        if (is_own && left_out_category) continue;
        const double views_c =
            static_cast<double>(ViewCount(sc.names[c])) - (is_own ? 1 : 0);
        const double ll = is_own ? own_ll : sc.data_ll[c];
        const double score = std::log(views_c / n_rest) + ll;
        if (score > best) {
          second = best;
          best = score;
          winner = c;
        } else if (score > second) {
          second = score;
        }
      }
      CategoryAnswer a;
      const bool winner_own = sc.names[winner] == own;
      const double s = (winner_own ? own_ll : sc.data_ll[winner]) / sc.mass;
      Judge(views_[i], sc.names[winner], s, i, a);
      const double margin =
          std::isfinite(second) ? (best - second) / sc.mass : kMarginLimit;
      // Both curves see every replayed answer: is the nearest category
      // the object's, and is the object of no taught category.
      a.margin = margin;
      const std::array<double, kCurveTerms> x = CurveTerms(a);
      terms.push_back(x);
      known_y.push_back(!left_out_category && winner_own ? 1 : 0);
      unknown_y.push_back(left_out_category ? 1 : 0);
    }
  }
  auto enough = [](const std::vector<int>& y) {
    size_t ones = 0;
    for (int v : y) ones += static_cast<size_t>(v);
    return ones >= kMinExamplesPerOutcome &&
           y.size() - ones >= kMinExamplesPerOutcome;
  };
  // Each curve is fitted when both outcomes were replayed often enough;
  // otherwise the default curve stays.
  auto fit = [&](const std::vector<int>& y, const Curve& fallback, Curve& curve,
                 size_t& examples) {
    const bool fitted = enough(y);
    curve = fitted ? FitLogistic<kCurveTerms>(terms, y, fallback) : fallback;
    examples = fitted ? y.size() : 0;
  };
  fit(known_y, kDefaultKnownCurve, calibration_.known,
      calibration_.known_examples);
  fit(unknown_y, kDefaultUnknownCurve, calibration_.unknown,
      calibration_.unknown_examples);
}

}  // namespace engram::models
