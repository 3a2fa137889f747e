#include "models/affordance_memory.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

namespace engram::models {
namespace {

using RowMatrixF =
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Status CheckDescriptor(const std::vector<float>& descriptor, size_t length) {
  if (descriptor.empty()) return InvalidArgumentError("descriptor is empty");
  if (length != 0 && descriptor.size() != length) {
    return InvalidArgumentError(
        "descriptor has " + std::to_string(descriptor.size()) +
        " values, the stored instances have " + std::to_string(length));
  }
  for (size_t i = 0; i < descriptor.size(); ++i) {
    if (!std::isfinite(descriptor[i])) {
      return InvalidArgumentError("descriptor[" + std::to_string(i) +
                                  "] is not finite");
    }
  }
  return OkStatus();
}

double ExactSquaredDistance(const float* a, const float* b, size_t n) {
  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double d = static_cast<double>(a[i]) - static_cast<double>(b[i]);
    sum += d * d;
  }
  return sum;
}

}  // namespace

Status ValidateParams(const AffordanceParams& params) {
  if (!(params.unknown_threshold > 0.0) ||
      !std::isfinite(params.unknown_threshold)) {
    return InvalidArgumentError(
        "unknown_threshold must be positive and finite");
  }
  return OkStatus();
}

AffordanceMemory::AffordanceMemory(AffordanceParams params)
    : params_(std::move(params)) {
  KS_CHECK(ValidateParams(params_).ok())
      << "invalid AffordanceParams: " << ValidateParams(params_).ToString();
}

Status AffordanceMemory::Teach(int64_t instance_id,
                               const std::string& affordance,
                               const std::vector<float>& descriptor) {
  if (affordance.empty()) {
    return InvalidArgumentError("affordance name is empty");
  }
  if (affordance == kUnknownAffordance) {
    return InvalidArgumentError(
        "affordance name 'Unknown' is reserved for unrecognised views");
  }
  RETURN_IF_ERROR(CheckDescriptor(descriptor, length_));
  if (row_of_.count(instance_id) > 0) {
    return AlreadyExistsError("affordance instance " +
                              std::to_string(instance_id) + " already exists");
  }
  if (length_ == 0) length_ = descriptor.size();
  const size_t row = ids_.size();
  const size_t needed = (row + 1) * length_;
  if (needed > rows_.capacity()) {
    rows_.reserve(std::max(needed, 2 * rows_.capacity()));
  }
  rows_.insert(rows_.end(), descriptor.begin(), descriptor.end());
  double norm = 0.0;
  for (float v : descriptor) norm += static_cast<double>(v) * v;
  squared_norms_.push_back(static_cast<float>(norm));
  ids_.push_back(instance_id);
  labels_.push_back(affordance);
  row_of_.emplace(instance_id, row);
  return OkStatus();
}

StatusOr<AffordanceAnswer> AffordanceMemory::Recognize(
    const std::vector<float>& descriptor) const {
  if (ids_.empty()) {
    return FailedPreconditionError("no affordance has been taught");
  }
  RETURN_IF_ERROR(CheckDescriptor(descriptor, length_));
  const auto n = static_cast<Eigen::Index>(ids_.size());
  const auto d = static_cast<Eigen::Index>(length_);
  const Eigen::Map<const RowMatrixF> instances(rows_.data(), n, d);
  const Eigen::Map<const Eigen::VectorXf> query(descriptor.data(), d);
  const Eigen::Map<const Eigen::VectorXf> norms(squared_norms_.data(), n);
  const float query_norm = query.squaredNorm();
  // ||b - q||^2 = ||b||^2 - 2 b.q + ||q||^2 for every row at once, in float.
  const Eigen::VectorXf approx =
      (norms.array() - 2.0f * (instances * query).array()).matrix();
  float best_approx = approx.minCoeff();
  // The float error of a d-term dot product is at most d * u * |b| |q| <=
  // d * u * (|b|^2 + |q|^2) / 2 (u = eps / 2); doubled for the factor 2 and
  // again for the norms' own rounding, it bounds the error of `approx`.
  // Every row within that bound of the smallest is re-scored exactly in
  // double, so the answer is the exact nearest neighbour (ties to the
  // smallest id), not float's guess.
  const float max_norm = norms.maxCoeff();
  const float slack = 2.0f * static_cast<float>(d) *
                          std::numeric_limits<float>::epsilon() *
                          (max_norm + query_norm) +
                      std::numeric_limits<float>::min();
  double best = std::numeric_limits<double>::infinity();
  size_t best_row = 0;
  for (Eigen::Index r = 0; r < n; ++r) {
    if (approx[r] > best_approx + slack) continue;
    const size_t row = static_cast<size_t>(r);
    const double exact = ExactSquaredDistance(rows_.data() + row * length_,
                                              descriptor.data(), length_);
    if (exact < best || (exact == best && ids_[row] < ids_[best_row])) {
      best = exact;
      best_row = row;
    }
  }
  AffordanceAnswer answer;
  answer.distance = std::sqrt(best);
  answer.nearest_instance = ids_[best_row];
  answer.nearest_affordance = labels_[best_row];
  answer.known = answer.distance <= params_.unknown_threshold;
  answer.affordance =
      answer.known ? labels_[best_row] : std::string(kUnknownAffordance);
  return answer;
}

void AffordanceMemory::RemoveRow(size_t row) {
  const size_t last = ids_.size() - 1;
  row_of_.erase(ids_[row]);
  if (row != last) {
    std::copy_n(rows_.data() + last * length_, length_,
                rows_.data() + row * length_);
    ids_[row] = ids_[last];
    labels_[row] = std::move(labels_[last]);
    squared_norms_[row] = squared_norms_[last];
    row_of_[ids_[row]] = row;
  }
  ids_.pop_back();
  labels_.pop_back();
  squared_norms_.pop_back();
  rows_.resize(last * length_);
  if (ids_.empty()) length_ = 0;
}

Status AffordanceMemory::ForgetInstance(int64_t instance_id) {
  auto it = row_of_.find(instance_id);
  if (it == row_of_.end()) {
    return NotFoundError("affordance instance " + std::to_string(instance_id) +
                         " is not known");
  }
  RemoveRow(it->second);
  return OkStatus();
}

size_t AffordanceMemory::ForgetAffordance(const std::string& affordance) {
  size_t removed = 0;
  for (size_t row = ids_.size(); row-- > 0;) {
    if (labels_[row] == affordance) {
      RemoveRow(row);
      ++removed;
    }
  }
  return removed;
}

std::vector<std::pair<std::string, size_t>> AffordanceMemory::Affordances()
    const {
  std::map<std::string, size_t> counts;
  for (const std::string& label : labels_) ++counts[label];
  return {counts.begin(), counts.end()};
}

std::vector<std::pair<int64_t, std::string>> AffordanceMemory::Instances()
    const {
  std::vector<std::pair<int64_t, std::string>> out;
  out.reserve(ids_.size());
  for (const auto& [id, row] : row_of_) out.emplace_back(id, labels_[row]);
  return out;
}

}  // namespace engram::models
