#include "models/category_model.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <set>

namespace engram::models {
namespace {

using RowMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Status CheckDescriptor(const std::vector<float>& descriptor, size_t length) {
  if (descriptor.empty()) {
    return InvalidArgumentError("descriptor is empty");
  }
  if (length != 0 && descriptor.size() != length) {
    return InvalidArgumentError(
        "descriptor has " + std::to_string(descriptor.size()) +
        " values, the model's descriptors have " + std::to_string(length));
  }
  for (size_t i = 0; i < descriptor.size(); ++i) {
    if (!std::isfinite(descriptor[i]) || descriptor[i] < 0.0f) {
      return InvalidArgumentError("descriptor[" + std::to_string(i) +
                                  "] must be finite and non-negative");
    }
  }
  return OkStatus();
}

// Grows `v` to hold `n` values, doubling its capacity, so that adding rows
// one by one costs O(row) amortised.
void GrowTo(std::vector<double>& v, size_t n) {
  if (n > v.capacity()) v.reserve(std::max(n, 2 * v.capacity()));
  v.resize(n, 0.0);
}

}  // namespace

std::string_view CountModeName(CountMode mode) {
  switch (mode) {
    case CountMode::kPointCounts:
      return "point_counts";
    case CountMode::kScaledMass:
      return "scaled_mass";
    case CountMode::kNormalized:
      return "normalized";
  }
  return "unknown";
}

StatusOr<CountMode> ParseCountMode(std::string_view name) {
  for (CountMode mode : {CountMode::kPointCounts, CountMode::kScaledMass,
                         CountMode::kNormalized}) {
    if (name == CountModeName(mode)) return mode;
  }
  return InvalidArgumentError(
      "count mode must be point_counts, scaled_mass "
      "or normalized, not '" +
      std::string(name) + "'");
}

Status ValidateParams(const CategoryModelParams& params) {
  if (!(params.scaled_mass > 0.0) || !std::isfinite(params.scaled_mass)) {
    return InvalidArgumentError("scaled_mass must be positive and finite");
  }
  switch (params.count_mode) {
    case CountMode::kPointCounts:
    case CountMode::kScaledMass:
    case CountMode::kNormalized:
      return OkStatus();
  }
  return InvalidArgumentError("count_mode is not a known mode");
}

CategoryModel::CategoryModel(CategoryModelParams params)
    : params_(std::move(params)) {
  KS_CHECK(ValidateParams(params_).ok())
      << "invalid CategoryModelParams: " << ValidateParams(params_).ToString();
}

Status CategoryModel::ContributionInto(const std::vector<float>& descriptor,
                                       size_t points_used,
                                       std::vector<double>& out) const {
  RETURN_IF_ERROR(CheckDescriptor(descriptor, length_));
  out.resize(descriptor.size());
  switch (params_.count_mode) {
    case CountMode::kPointCounts: {
      if (points_used == 0) {
        return InvalidArgumentError(
            "points_used must be positive in point-count mode");
      }
      const double n = static_cast<double>(points_used);
      // Each projection's histogram is its point counts over points_used;
      // rounding undoes the float quantisation of the stored histogram.
      for (size_t i = 0; i < descriptor.size(); ++i) {
        out[i] = std::round(static_cast<double>(descriptor[i]) * n);
      }
      break;
    }
    case CountMode::kScaledMass:
      for (size_t i = 0; i < descriptor.size(); ++i) {
        out[i] = static_cast<double>(descriptor[i]) * params_.scaled_mass;
      }
      break;
    case CountMode::kNormalized:
      for (size_t i = 0; i < descriptor.size(); ++i) {
        out[i] = static_cast<double>(descriptor[i]);
      }
      break;
  }
  return OkStatus();
}

StatusOr<std::vector<double>> CategoryModel::Contribution(
    const std::vector<float>& descriptor, size_t points_used) const {
  std::vector<double> x;
  RETURN_IF_ERROR(ContributionInto(descriptor, points_used, x));
  return x;
}

double CategoryModel::LeaveOutLogLikelihood(
    std::string_view category, const std::vector<double>& x,
    const std::vector<double>& removed) const {
  auto it = row_of_.find(category);
  KS_CHECK(it != row_of_.end()) << "unknown category " << category;
  KS_CHECK(x.size() == length_ && removed.size() == length_);
  const double* a = accumulators_.data() + it->second * length_;
  double total = 0.0;
  for (size_t i = 0; i < length_; ++i) {
    total += std::max(a[i] - removed[i], 0.0) + 1.0;
  }
  const double log_total = std::log(total);
  double sum = 0.0;
  for (size_t i = 0; i < length_; ++i) {
    if (x[i] == 0.0) continue;
    sum +=
        x[i] * (std::log(std::max(a[i] - removed[i], 0.0) + 1.0) - log_total);
  }
  return sum;
}

void CategoryModel::RefreshRow(size_t row) {
  const double* a = accumulators_.data() + row * length_;
  double* l = log_likelihood_.data() + row * length_;
  double total = 0.0;
  for (size_t i = 0; i < length_; ++i) total += a[i] + 1.0;
  const double log_total = std::log(total);
  for (size_t i = 0; i < length_; ++i) l[i] = std::log(a[i] + 1.0) - log_total;
}

Status CategoryModel::Teach(const std::string& category,
                            const std::vector<float>& descriptor,
                            size_t points_used) {
  if (category.empty()) {
    return InvalidArgumentError("category name is empty");
  }
  std::vector<double> x;
  RETURN_IF_ERROR(ContributionInto(descriptor, points_used, x));
  if (length_ == 0) length_ = descriptor.size();
  auto it = row_of_.find(category);
  size_t row;
  if (it == row_of_.end()) {
    row = names_.size();
    names_.push_back(category);
    views_.push_back(0);
    row_of_.emplace(category, row);
    GrowTo(accumulators_, (row + 1) * length_);
    GrowTo(log_likelihood_, (row + 1) * length_);
  } else {
    row = it->second;
  }
  double* a = accumulators_.data() + row * length_;
  for (size_t i = 0; i < length_; ++i) a[i] += x[i];
  views_[row] += 1;
  total_views_ += 1;
  RefreshRow(row);
  return OkStatus();
}

StatusOr<Classification> CategoryModel::Classify(
    const std::vector<float>& descriptor, size_t points_used) const {
  if (names_.empty()) {
    return FailedPreconditionError("no category has been taught");
  }
  std::vector<double> x;
  RETURN_IF_ERROR(ContributionInto(descriptor, points_used, x));
  const size_t categories = names_.size();
  const Eigen::Map<const RowMatrix> log_likelihood(
      log_likelihood_.data(), static_cast<Eigen::Index>(categories),
      static_cast<Eigen::Index>(length_));
  const Eigen::Map<const Eigen::VectorXd> query(
      x.data(), static_cast<Eigen::Index>(length_));
  const double log_total = std::log(static_cast<double>(total_views_));
  Classification result;
  result.scores.resize(categories);
  // One dot product per row (not a blocked matrix-vector product), so that a
  // row's score does not depend on where the row sits: a model rebuilt from
  // its state, rows in another order, answers bit-identically.
  for (size_t k = 0; k < categories; ++k) {
    const double s =
        std::log(static_cast<double>(views_[k])) - log_total +
        log_likelihood.row(static_cast<Eigen::Index>(k)).dot(query);
    result.scores[k] = {names_[k], 0.0, s};
  }
  std::sort(result.scores.begin(), result.scores.end(),
            [](const CategoryScore& a, const CategoryScore& b) {
              if (a.log_likelihood != b.log_likelihood) {
                return a.log_likelihood > b.log_likelihood;
              }
              return a.category < b.category;
            });
  // Posteriors by log-sum-exp around the maximum, summed in the sorted
  // order for the same reason.
  const double best = result.scores.front().log_likelihood;
  double sum = 0.0;
  for (const CategoryScore& c : result.scores) {
    sum += std::exp(c.log_likelihood - best);
  }
  for (CategoryScore& c : result.scores) {
    c.posterior = std::exp(c.log_likelihood - best) / sum;
  }
  result.category = result.scores.front().category;
  return result;
}

Status CategoryModel::Forget(const std::string& category) {
  auto it = row_of_.find(category);
  if (it == row_of_.end()) {
    return NotFoundError("category '" + category + "' is not known");
  }
  const size_t row = it->second;
  const size_t last = names_.size() - 1;
  total_views_ -= views_[row];
  row_of_.erase(it);
  if (row != last) {
    // Swap-remove: O(length), the other rows are untouched.
    std::copy_n(accumulators_.data() + last * length_, length_,
                accumulators_.data() + row * length_);
    std::copy_n(log_likelihood_.data() + last * length_, length_,
                log_likelihood_.data() + row * length_);
    names_[row] = std::move(names_[last]);
    views_[row] = views_[last];
    row_of_[names_[row]] = row;
  }
  names_.pop_back();
  views_.pop_back();
  accumulators_.resize(last * length_);
  log_likelihood_.resize(last * length_);
  if (names_.empty()) length_ = 0;
  return OkStatus();
}

std::vector<std::string> CategoryModel::Categories() const {
  std::vector<std::string> names;
  names.reserve(row_of_.size());
  for (const auto& [name, row] : row_of_) names.push_back(name);
  return names;
}

size_t CategoryModel::ViewCount(const std::string& category) const {
  auto it = row_of_.find(category);
  return it == row_of_.end() ? 0 : static_cast<size_t>(views_[it->second]);
}

size_t CategoryModel::TotalViews() const {
  return static_cast<size_t>(total_views_);
}

std::vector<CategoryModel::CategoryState> CategoryModel::ExportState() const {
  std::vector<CategoryState> state;
  state.reserve(row_of_.size());
  for (const auto& [name, row] : row_of_) {
    const double* a = accumulators_.data() + row * length_;
    state.push_back({name, views_[row], std::vector<double>(a, a + length_)});
  }
  return state;
}

StatusOr<CategoryModel> CategoryModel::FromState(
    CategoryModelParams params, const std::vector<CategoryState>& state) {
  RETURN_IF_ERROR(ValidateParams(params));
  CategoryModel model(params);
  std::set<std::string> seen;
  for (const CategoryState& c : state) {
    const std::string where = "category '" + c.name + "'";
    if (c.name.empty()) return InvalidArgumentError("category name is empty");
    if (!seen.insert(c.name).second) {
      return InvalidArgumentError(where + " appears twice");
    }
    if (c.views == 0) return InvalidArgumentError(where + " has no views");
    if (c.accumulators.empty()) {
      return InvalidArgumentError(where + " has no accumulators");
    }
    if (model.length_ == 0) model.length_ = c.accumulators.size();
    if (c.accumulators.size() != model.length_) {
      return InvalidArgumentError(where + " has " +
                                  std::to_string(c.accumulators.size()) +
                                  " accumulators, the first category has " +
                                  std::to_string(model.length_));
    }
    for (double a : c.accumulators) {
      if (!std::isfinite(a) || a < 0.0) {
        return InvalidArgumentError(
            where + " has a negative or non-finite accumulator");
      }
    }
    const size_t row = model.names_.size();
    model.names_.push_back(c.name);
    model.views_.push_back(c.views);
    model.row_of_.emplace(c.name, row);
    model.total_views_ += c.views;
    model.accumulators_.insert(model.accumulators_.end(),
                               c.accumulators.begin(), c.accumulators.end());
    model.log_likelihood_.resize(model.accumulators_.size());
    model.RefreshRow(row);
  }
  return model;
}

}  // namespace engram::models
