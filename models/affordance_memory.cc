#include "models/affordance_memory.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#include <immintrin.h>
#define ENGRAM_HAVE_X86 1
#endif

namespace engram::models {
namespace {

using RowMatrixF =
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

constexpr float kMaxHalf = 65504.0f;
constexpr double kFloatEps = std::numeric_limits<float>::epsilon();

// IEEE binary16, round to nearest even. @pre |f| <= kMaxHalf, f finite.
uint16_t FloatToHalf(float f) {
  uint32_t x;
  std::memcpy(&x, &f, sizeof(x));
  const uint32_t sign = (x >> 16) & 0x8000u;
  const uint32_t magnitude = x & 0x7fffffffu;
  if (magnitude < 0x38800000u) {  // below 2^-14: a half subnormal (or 0)
    // Scaling by 2^24 is exact; nearbyint rounds to nearest even.
    const float scaled = std::fabs(f) * 16777216.0f;
    return static_cast<uint16_t>(sign |
                                 static_cast<uint32_t>(std::nearbyint(scaled)));
  }
  const uint32_t rounded = magnitude + 0x0fffu + ((magnitude >> 13) & 1u);
  return static_cast<uint16_t>(sign | ((rounded >> 13) - (112u << 10)));
}

float HalfToFloat(uint16_t h) {
  const uint32_t sign = static_cast<uint32_t>(h & 0x8000u) << 16;
  const uint32_t exponent = (h >> 10) & 0x1fu;
  const uint32_t mantissa = h & 0x3ffu;
  if (exponent == 0) {
    const float v = static_cast<float>(mantissa) * 5.9604644775390625e-8f;
    return sign ? -v : v;
  }
  const uint32_t bits = sign | ((exponent + 112u) << 23) | (mantissa << 13);
  float f;
  std::memcpy(&f, &bits, sizeof(f));
  return f;
}

#ifdef ENGRAM_HAVE_X86
bool CpuHasAvx2FmaF16c() {
  static const bool has = [] {
    __builtin_cpu_init();
    // F16C by CPUID leaf 1 (ECX bit 29): clang's __builtin_cpu_supports
    // does not know the name.
    unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
    const bool f16c =
        __get_cpuid(1, &eax, &ebx, &ecx, &edx) != 0 && (ecx & bit_F16C) != 0;
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
           f16c;
  }();
  return has;
}

// out[r] = (half row r) . q for every row; rows are `stride` halves apart,
// stride a multiple of 16 with zero padding, q padded likewise.
__attribute__((target("avx2,fma,f16c"))) void HalfDots(const uint16_t* rows,
                                                       size_t n, size_t stride,
                                                       const float* q,
                                                       float* out) {
  for (size_t r = 0; r < n; ++r) {
    const uint16_t* row = rows + r * stride;
    __m256 acc0 = _mm256_setzero_ps();
    __m256 acc1 = _mm256_setzero_ps();
    for (size_t j = 0; j < stride; j += 16) {
      const __m128i h0 =
          _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + j));
      const __m128i h1 =
          _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + j + 8));
      acc0 = _mm256_fmadd_ps(_mm256_cvtph_ps(h0), _mm256_loadu_ps(q + j), acc0);
      acc1 = _mm256_fmadd_ps(_mm256_cvtph_ps(h1), _mm256_loadu_ps(q + j + 8),
                             acc1);
    }
    const __m256 acc = _mm256_add_ps(acc0, acc1);
    __m128 sum =
        _mm_add_ps(_mm256_castps256_ps128(acc), _mm256_extractf128_ps(acc, 1));
    sum = _mm_add_ps(sum, _mm_movehl_ps(sum, sum));
    sum = _mm_add_ss(sum, _mm_shuffle_ps(sum, sum, 1));
    out[r] = _mm_cvtss_f32(sum);
  }
}
#else
bool CpuHasAvx2FmaF16c() { return false; }
void HalfDots(const uint16_t*, size_t, size_t, const float*, float*) {}
#endif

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

// nearest_other_id_ of a sample row whose nearest is not known yet.
constexpr int64_t kNeedsRescan = std::numeric_limits<int64_t>::min();

template <typename T>
void AppendGrowing(std::vector<T>& v, size_t extra) {
  const size_t needed = v.size() + extra;
  if (needed > v.capacity()) v.reserve(std::max(needed, 2 * v.capacity()));
}

}  // namespace

std::string_view UnknownRuleName(UnknownRule rule) {
  switch (rule) {
    case UnknownRule::kAbsolute:
      return "absolute";
    case UnknownRule::kRelativeToSpread:
      return "relative_to_spread";
  }
  return "absolute";
}

StatusOr<UnknownRule> ParseUnknownRule(std::string_view name) {
  if (name == "absolute") return UnknownRule::kAbsolute;
  if (name == "relative_to_spread") return UnknownRule::kRelativeToSpread;
  return InvalidArgumentError(
      "unknown rule must be absolute or relative_to_spread, got '" +
      std::string(name) + "'");
}

Status ValidateParams(const AffordanceParams& params) {
  if (!(params.unknown_threshold > 0.0) ||
      !std::isfinite(params.unknown_threshold)) {
    return InvalidArgumentError(
        "unknown_threshold must be positive and finite");
  }
  if (!(params.relative_threshold > 0.0) ||
      !std::isfinite(params.relative_threshold)) {
    return InvalidArgumentError(
        "relative_threshold must be positive and finite");
  }
  if (params.spread_sample < 1) {
    return InvalidArgumentError("spread_sample must be at least 1");
  }
  if (params.unknown_rule != UnknownRule::kAbsolute &&
      params.unknown_rule != UnknownRule::kRelativeToSpread) {
    return InvalidArgumentError("unknown_rule is not a known rule");
  }
  return OkStatus();
}

AffordanceMemory::AffordanceMemory(AffordanceParams params)
    : params_(std::move(params)), threshold_(params_.unknown_threshold) {
  KS_CHECK(ValidateParams(params_).ok())
      << "invalid AffordanceParams: " << ValidateParams(params_).ToString();
}

void AffordanceMemory::RescanNearestOther(size_t row) {
  const std::vector<float> own(
      rows_.begin() + static_cast<long>(row * length_),
      rows_.begin() + static_cast<long>((row + 1) * length_));
  double best = std::numeric_limits<double>::infinity();
  int64_t best_id = -1;
  for (size_t r = 0; r < ids_.size(); ++r) {
    if (labels_[r] == labels_[row]) continue;
    const double d = ExactSquaredDistance(r, own);
    if (d < best || (d == best && ids_[r] < best_id)) {
      best = d;
      best_id = ids_[r];
    }
  }
  nearest_other_sq_[row] = best;
  nearest_other_id_[row] = best_id;
}

void AffordanceMemory::UpdateThreshold() {
  spread_ = 0.0;
  threshold_ = params_.unknown_threshold;
  if (params_.unknown_rule != UnknownRule::kRelativeToSpread) return;
  std::vector<double> finite;
  const size_t sample = std::min(nearest_other_sq_.size(),
                                 static_cast<size_t>(params_.spread_sample));
  finite.reserve(sample);
  for (size_t r = 0; r < sample; ++r) {
    if (std::isfinite(nearest_other_sq_[r])) {
      finite.push_back(nearest_other_sq_[r]);
    }
  }
  if (finite.empty()) return;
  // The median (the lower one of an even count: no interpolation, so the
  // value is one instance's distance).
  const size_t mid = (finite.size() - 1) / 2;
  std::nth_element(finite.begin(), finite.begin() + static_cast<long>(mid),
                   finite.end());
  spread_ = std::sqrt(finite[mid]);
  if (spread_ > 0.0) threshold_ = params_.relative_threshold * spread_;
}

double AffordanceMemory::ExactSquaredDistance(
    size_t row, const std::vector<float>& descriptor) const {
  const float* b = rows_.data() + row * length_;
  double sum = 0.0;
  for (size_t j = 0; j < length_; ++j) {
    const double d =
        static_cast<double>(b[j]) - static_cast<double>(descriptor[j]);
    sum += d * d;
  }
  return sum;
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
  if (length_ == 0) {
    length_ = descriptor.size();
    half_stride_ = (length_ + 15) / 16 * 16;
  }
  AppendGrowing(rows_, length_);
  AppendGrowing(half_rows_, half_stride_);
  rows_.insert(rows_.end(), descriptor.begin(), descriptor.end());

  // The half copy and how far it is from the exact row.
  double norm = 0.0, half_norm = 0.0, error = 0.0;
  bool fits = true;
  for (float v : descriptor) fits = fits && std::fabs(v) <= kMaxHalf;
  for (size_t j = 0; j < half_stride_; ++j) {
    const float v = j < length_ ? descriptor[j] : 0.0f;
    const uint16_t h = fits ? FloatToHalf(v) : 0;
    half_rows_.push_back(h);
    const double exact = v;
    const double approx = HalfToFloat(h);
    norm += exact * exact;
    half_norm += approx * approx;
    error += (exact - approx) * (exact - approx);
  }
  squared_norms_.push_back(norm);
  half_norms_.push_back(std::sqrt(half_norm));
  half_errors_.push_back(fits ? std::sqrt(error)
                              : std::numeric_limits<double>::infinity());
  ids_.push_back(instance_id);
  labels_.push_back(affordance);
  row_of_.emplace(instance_id, ids_.size() - 1);
  if (params_.unknown_rule == UnknownRule::kRelativeToSpread) {
    // The new row against the sample rows (the first spread_sample rows):
    // theirs is updated if it is nearer, and while the memory is no larger
    // than the sample, the new row is a sample row and gets its own.
    const size_t row = ids_.size() - 1;
    const size_t sample = static_cast<size_t>(params_.spread_sample);
    double best = std::numeric_limits<double>::infinity();
    int64_t best_id = -1;
    for (size_t r = 0; r < std::min(row, sample); ++r) {
      if (labels_[r] == affordance) continue;
      const double d = ExactSquaredDistance(r, descriptor);
      if (d < best || (d == best && ids_[r] < best_id)) {
        best = d;
        best_id = ids_[r];
      }
      if (d < nearest_other_sq_[r] ||
          (d == nearest_other_sq_[r] && instance_id < nearest_other_id_[r])) {
        nearest_other_sq_[r] = d;
        nearest_other_id_[r] = instance_id;
      }
    }
    nearest_other_sq_.push_back(best);
    nearest_other_id_.push_back(best_id);
    UpdateThreshold();
  }
  return OkStatus();
}

StatusOr<AffordanceAnswer> AffordanceMemory::Recognize(
    const std::vector<float>& descriptor) const {
  if (ids_.empty()) {
    return FailedPreconditionError("no affordance has been taught");
  }
  RETURN_IF_ERROR(CheckDescriptor(descriptor, length_));
  const size_t n = ids_.size();
  double query_norm2 = 0.0;
  float query_max = 0.0f;
  for (float v : descriptor) {
    query_norm2 += static_cast<double>(v) * v;
    query_max = std::max(query_max, std::fabs(v));
  }
  const double query_norm = std::sqrt(query_norm2);

  // Pass 1: approximate b.q for every row, and per row a bound on its error:
  // |b~.q - b.q| <= ||b - b~|| ||q|| (Cauchy-Schwarz), plus the float
  // rounding of a d-term dot product, <= 2 d eps ||b~|| ||q|| (generous).
  std::vector<float> dots(n);
  std::vector<double> bound(n);
  const bool half = params_.half_precision_scan && CpuHasAvx2FmaF16c() &&
                    query_max <= 1e6f;  // keeps every product far from overflow
  if (half) {
    std::vector<float> q(half_stride_, 0.0f);
    std::copy(descriptor.begin(), descriptor.end(), q.begin());
    HalfDots(half_rows_.data(), n, half_stride_, q.data(), dots.data());
    const double rounding = 2.0 * static_cast<double>(half_stride_) * kFloatEps;
    for (size_t r = 0; r < n; ++r) {
      bound[r] =
          (half_errors_[r] + rounding * half_norms_[r]) * query_norm + 1e-30;
    }
  } else {
    const auto rows = static_cast<Eigen::Index>(n);
    const auto cols = static_cast<Eigen::Index>(length_);
    const Eigen::Map<const RowMatrixF> instances(rows_.data(), rows, cols);
    const Eigen::Map<const Eigen::VectorXf> query(descriptor.data(), cols);
    Eigen::Map<Eigen::VectorXf>(dots.data(), rows).noalias() =
        instances * query;
    const double rounding = 2.0 * static_cast<double>(length_) * kFloatEps;
    for (size_t r = 0; r < n; ++r) {
      bound[r] = rounding * std::sqrt(squared_norms_[r]) * query_norm + 1e-30;
    }
  }
  // ||b - q||^2 - ||q||^2 = ||b||^2 - 2 b.q lies in [lower, upper].
  double best_upper = std::numeric_limits<double>::infinity();
  for (size_t r = 0; r < n; ++r) {
    const double upper = squared_norms_[r] - 2.0 * dots[r] + 2.0 * bound[r];
    best_upper = std::min(best_upper, upper);
  }
  // Pass 2: every row the bound cannot rule out is re-scored exactly, so the
  // answer is the true nearest neighbour (ties to the smallest id).
  double best = std::numeric_limits<double>::infinity();
  size_t best_row = 0;
  size_t checks = 0;
  for (size_t r = 0; r < n; ++r) {
    const double lower = squared_norms_[r] - 2.0 * dots[r] - 2.0 * bound[r];
    if (!(lower <= best_upper)) continue;
    ++checks;
    const double exact = ExactSquaredDistance(r, descriptor);
    if (exact < best || (exact == best && ids_[r] < ids_[best_row])) {
      best = exact;
      best_row = r;
    }
  }
  if (!std::isfinite(best)) {
    // Only reachable if the bounds themselves overflowed: scan exactly.
    checks = n;
    for (size_t r = 0; r < n; ++r) {
      const double exact = ExactSquaredDistance(r, descriptor);
      if (exact < best || (exact == best && ids_[r] < ids_[best_row])) {
        best = exact;
        best_row = r;
      }
    }
  }
  AffordanceAnswer answer;
  answer.distance = std::sqrt(best);
  answer.nearest_instance = ids_[best_row];
  answer.nearest_affordance = labels_[best_row];
  answer.exact_checks = checks;
  answer.threshold = threshold_;
  answer.known = answer.distance <= threshold_;
  answer.affordance =
      answer.known ? labels_[best_row] : std::string(kUnknownAffordance);
  return answer;
}

void AffordanceMemory::RemoveRow(size_t row) {
  const size_t last = ids_.size() - 1;
  row_of_.erase(ids_[row]);
  if (row != last) {
    // Swap-remove: the last instance moves into the freed row, O(length).
    std::copy_n(rows_.data() + last * length_, length_,
                rows_.data() + row * length_);
    std::copy_n(half_rows_.data() + last * half_stride_, half_stride_,
                half_rows_.data() + row * half_stride_);
    ids_[row] = ids_[last];
    labels_[row] = std::move(labels_[last]);
    squared_norms_[row] = squared_norms_[last];
    half_norms_[row] = half_norms_[last];
    half_errors_[row] = half_errors_[last];
    if (!nearest_other_sq_.empty()) {
      nearest_other_sq_[row] = nearest_other_sq_[last];
      nearest_other_id_[row] = nearest_other_id_[last];
      // A row moved into the sample has no nearest of its own yet.
      if (row < static_cast<size_t>(params_.spread_sample) &&
          last >= static_cast<size_t>(params_.spread_sample)) {
        nearest_other_sq_[row] = std::numeric_limits<double>::infinity();
        nearest_other_id_[row] = kNeedsRescan;
      }
    }
    row_of_[ids_[row]] = row;
  }
  ids_.pop_back();
  labels_.pop_back();
  squared_norms_.pop_back();
  half_norms_.pop_back();
  half_errors_.pop_back();
  if (!nearest_other_sq_.empty()) {
    nearest_other_sq_.pop_back();
    nearest_other_id_.pop_back();
  }
  rows_.resize(last * length_);
  half_rows_.resize(last * half_stride_);
  if (ids_.empty()) {
    length_ = 0;
    half_stride_ = 0;
  }
}

Status AffordanceMemory::ForgetInstance(int64_t instance_id) {
  auto it = row_of_.find(instance_id);
  if (it == row_of_.end()) {
    return NotFoundError("affordance instance " + std::to_string(instance_id) +
                         " is not known");
  }
  RemoveRow(it->second);
  RepairNearestOther({instance_id});
  return OkStatus();
}

size_t AffordanceMemory::ForgetAffordance(const std::string& affordance) {
  size_t removed = 0;
  std::vector<int64_t> gone;
  for (size_t row = ids_.size(); row-- > 0;) {
    if (labels_[row] == affordance) {
      gone.push_back(ids_[row]);
      RemoveRow(row);
      ++removed;
    }
  }
  if (removed > 0) RepairNearestOther(gone);
  return removed;
}

void AffordanceMemory::RepairNearestOther(const std::vector<int64_t>& gone) {
  if (params_.unknown_rule != UnknownRule::kRelativeToSpread) return;
  const std::set<int64_t> removed(gone.begin(), gone.end());
  const size_t sample =
      std::min(ids_.size(), static_cast<size_t>(params_.spread_sample));
  for (size_t row = 0; row < sample; ++row) {
    if (nearest_other_id_[row] == kNeedsRescan ||
        removed.count(nearest_other_id_[row]) > 0) {
      RescanNearestOther(row);
    }
  }
  UpdateThreshold();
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
