#include "tools/eval/http_learner.h"

#include <cmath>
#include <cstring>

#include "api/messages.h"
#include "perception/cloud_io.h"

namespace engram::eval {
namespace {

using api::Json;

std::string Bits(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

// Exact equality, NaN equal to NaN (an empty window's accuracy).
bool Same(double a, double b) {
  return std::memcmp(&a, &b, sizeof(a)) == 0 || a == b;
}

StatusOr<const Json*> Member(const Json& obj, const char* key,
                             const std::string& where) {
  const Json* v = api::Find(obj, key);
  if (v == nullptr) {
    return FailedPreconditionError("GET /v1/info: " + where + "/" + key +
                                   " is missing (is this engramd?)");
  }
  return v;
}

// `parsed`, a name the server reported parsed into one of ours; an unknown
// name is FailedPrecondition, saying whose (`what`) it is.
template <typename T>
StatusOr<T> Reported(StatusOr<T> parsed, const std::string& what) {
  if (!parsed.ok()) {
    return FailedPreconditionError("the server's " + what + ": " +
                                   parsed.status().message());
  }
  return parsed;
}

}  // namespace

StatusOr<ServerConfiguration> CheckServerForEvaluation(client::Client& client) {
  ASSIGN_OR_RETURN(Json info, client.Info());
  ServerConfiguration out;
  ASSIGN_OR_RETURN(const Json* params, Member(info, "parameters", ""));
  ASSIGN_OR_RETURN(const Json* good, Member(*params, "good", "/parameters"));
  ASSIGN_OR_RETURN(const Json* cm,
                   Member(*params, "category_model", "/parameters"));
  ASSIGN_OR_RETURN(const Json* counts, Member(info, "counts", ""));

  const Json* bins = api::Find(*good, "bins");
  const Json* rule = api::Find(*good, "sign_rule");
  if (bins == nullptr || !bins->is_number_integer() || rule == nullptr ||
      !rule->is_string()) {
    return FailedPreconditionError(
        "GET /v1/info: /parameters/good needs bins and sign_rule");
  }
  out.descriptor.kind = DescriptorKind::kGood;
  out.descriptor.good.bins = bins->get<int>();
  ASSIGN_OR_RETURN(out.descriptor.good.sign_rule,
                   Reported(perception::ParseSignRule(rule->get<std::string>()),
                            "GOOD sign rule"));
  // Newer servers may report these; the in-process defaults are assumed
  // otherwise (engramd has no flag for them).
  if (const Json* t = api::Find(*good, "sign_threshold"); t && t->is_number()) {
    out.descriptor.good.sign_threshold = t->get<double>();
  }
  if (const Json* m = api::Find(*good, "support_margin"); m && m->is_number()) {
    out.descriptor.good.support_margin = m->get<double>();
  }

  const Json* mode = api::Find(*cm, "count_mode");
  if (mode == nullptr || !mode->is_string()) {
    return FailedPreconditionError(
        "GET /v1/info: /parameters/category_model/count_mode is missing");
  }
  ASSIGN_OR_RETURN(
      out.learner.params.count_mode,
      Reported(models::ParseCountMode(mode->get<std::string>()), "count mode"));
  const models::CountMode count_mode = out.learner.params.count_mode;
  if (const Json* m = api::Find(*cm, "scaled_mass"); m && m->is_number()) {
    out.learner.params.scaled_mass = m->get<double>();
  }
  out.learner.name = "nb-" + std::string(models::CountModeName(count_mode));
  // engramd answers by its recognizer's open-set rule.
  const models::RecognizerParams served;
  out.learner.rule = served.rule;
  out.learner.threshold = served.unknown_threshold;
  out.learner.decide_by_confidence = served.decide_by_confidence;
  if (count_mode == models::CountMode::kScaledMass) {
    char mass[64];
    std::snprintf(mass, sizeof(mass), ":%g", out.learner.params.scaled_mass);
    out.learner.name += mass;
  }

  const int64_t categories = counts->value("categories", int64_t{-1});
  const int64_t views = counts->value("views", int64_t{-1});
  if (categories != 0 || views != 0) {
    return FailedPreconditionError(
        "the server's knowledge base holds " + std::to_string(categories) +
        " categories and " + std::to_string(views) +
        " views; the evaluation needs an empty one (every stored category "
        "takes part in recognition): start engramd on a new --db");
  }
  out.info = std::move(info);
  return out;
}

Status MatchServer(const ServerConfiguration& server,
                   const DescriptorSpec& descriptor,
                   const LearnerSpec& learner) {
  const perception::GoodParams& s = server.descriptor.good;
  if (descriptor.kind != DescriptorKind::kGood) {
    return FailedPreconditionError("descriptor " + descriptor.Label() +
                                   ": the server computes GOOD only");
  }
  if (descriptor.good.bins != s.bins ||
      descriptor.good.sign_rule != s.sign_rule ||
      descriptor.good.sign_threshold != s.sign_threshold ||
      descriptor.good.support_margin != s.support_margin) {
    return FailedPreconditionError(
        "descriptor " + descriptor.Label() + " differs from the server's " +
        server.descriptor.Label() +
        " (engramd's --bins applies to a new database)");
  }
  if (learner.nearest_neighbour) {
    return FailedPreconditionError("learner " + learner.name +
                                   ": the server runs naive Bayes");
  }
  const models::CategoryModelParams& p = server.learner.params;
  if (learner.params.count_mode != p.count_mode ||
      (p.count_mode == models::CountMode::kScaledMass &&
       learner.params.scaled_mass != p.scaled_mass)) {
    return FailedPreconditionError(
        "learner " + learner.name + " differs from the server's " +
        server.learner.name + " (engramd --count-mode)");
  }
  return OkStatus();
}

HttpLearner::HttpLearner(client::Client* client,
                         const std::vector<std::string>& paths)
    : client_(client), paths_(paths) {}

template <typename T>
StatusOr<T> HttpLearner::Checked(StatusOr<T> result) {
  ++requests_;
  const client::Exchange& sent = client_->last_exchange();
  const int http_status = sent.response.status;
  last_failure_unreachable_ = !result.ok() && http_status == 0;
  if (result.ok() || http_status == 0 ||
      (http_status >= 200 && http_status < 300)) {
    return result;
  }
  return result.status().WithContext(sent.method + " " + sent.path +
                                     " answered " +
                                     std::to_string(http_status));
}

StatusOr<const api::WireCloud*> HttpLearner::Load(ViewId view) {
  if (view >= paths_.size()) {
    return InvalidArgumentError("view " + std::to_string(view) +
                                " is not in the dataset");
  }
  if (loaded_view_ != view) {
    ASSIGN_OR_RETURN(perception::CloudReadResult read,
                     perception::ReadPointCloudFile(paths_[view]));
    loaded_.frame = "eval";
    loaded_.points.clear();
    loaded_.points.reserve(read.cloud.size());
    for (const auto& p : read.cloud.points) {
      loaded_.points.push_back({p.x(), p.y(), p.z()});
    }
    loaded_view_ = view;
  }
  return &loaded_;
}

Status HttpLearner::TeachView(ViewId view, const std::string& category,
                              bool correction) {
  ASSIGN_OR_RETURN(const api::WireCloud* cloud, Load(view));
  api::TeachViewRequest r;
  r.cloud = *cloud;
  r.correction = correction;
  StatusOr<api::TeachViewResponse> taught =
      Checked(client_->TeachView(category, r));
  const int http_status = client_->last_exchange().response.status;
  if (http_status >= 200 && http_status < 300) taught_.insert(category);
  return taught.status();
}

Status HttpLearner::Teach(ViewId view, const std::string& category) {
  return TeachView(view, category, false);
}

Status HttpLearner::Correct(ViewId view, const std::string& category) {
  return TeachView(view, category, true);
}

StatusOr<std::string> HttpLearner::Ask(ViewId view) {
  ASSIGN_OR_RETURN(const api::WireCloud* cloud, Load(view));
  api::RecognizeRequest r;
  r.cloud = *cloud;
  r.top = 1;
  ASSIGN_OR_RETURN(api::RecognizeResponse out, Checked(client_->Recognize(r)));
  if (!out.category) {
    return FailedPreconditionError("the server gave no category: " +
                                   out.reason);
  }
  return *out.category;
}

Status HttpLearner::Reset() {
  for (const std::string& category : taught_) {
    RETURN_IF_ERROR(Checked(client_->DeleteCategory(category)).status());
  }
  taught_.clear();
  ASSIGN_OR_RETURN(Json info, Checked(client_->Info()));
  const Json counts = info.value("counts", Json::object());
  if (counts.value("categories", -1) != 0 || counts.value("views", -1) != 0) {
    return FailedPreconditionError(
        "the server still holds " + counts.dump() +
        " after the evaluation deleted its categories: another client is "
        "teaching it");
  }
  return OkStatus();
}

std::optional<std::string> FirstDifference(const ExperimentResult& a,
                                           const ExperimentResult& b) {
  if (a.category_order != b.category_order) return "category order";
  if (a.introductions.size() != b.introductions.size()) {
    return "introductions: " + std::to_string(a.introductions.size()) + " vs " +
           std::to_string(b.introductions.size());
  }
  for (size_t i = 0; i < a.introductions.size(); ++i) {
    const Introduction& x = a.introductions[i];
    const Introduction& y = b.introductions[i];
    if (x.after_asks != y.after_asks || x.category != y.category ||
        x.known_categories != y.known_categories ||
        x.views_taught != y.views_taught) {
      return "introduction " + std::to_string(i + 1) + " (" + x.category +
             " after " + std::to_string(x.after_asks) + " asks vs " +
             y.category + " after " + std::to_string(y.after_asks) + ")";
    }
  }
  const size_t n = std::min(a.iterations.size(), b.iterations.size());
  for (size_t i = 0; i < n; ++i) {
    const Iteration& x = a.iterations[i];
    const Iteration& y = b.iterations[i];
    if (x.ask != y.ask || x.view != y.view || x.category != y.category ||
        x.answer != y.answer || x.correct != y.correct ||
        !Same(x.protocol_accuracy, y.protocol_accuracy) ||
        x.known_categories != y.known_categories) {
      return "ask " + std::to_string(x.ask) + ": view " +
             std::to_string(x.view) + " (" + x.category + ") answered '" +
             x.answer + "' vs view " + std::to_string(y.view) + " answered '" +
             y.answer + "'";
    }
  }
  if (a.iterations.size() != b.iterations.size()) {
    return "iterations: " + std::to_string(a.iterations.size()) + " vs " +
           std::to_string(b.iterations.size());
  }
  if (a.recorded_accuracies.size() != b.recorded_accuracies.size()) {
    return "recorded accuracies: count";
  }
  for (size_t i = 0; i < a.recorded_accuracies.size(); ++i) {
    if (!Same(a.recorded_accuracies[i], b.recorded_accuracies[i])) {
      return "recorded accuracy " + std::to_string(i) + ": " +
             Bits(a.recorded_accuracies[i]) + " vs " +
             Bits(b.recorded_accuracies[i]);
    }
  }
  if (a.stop != b.stop || a.all_learned != b.all_learned) return "stop";
  if (a.qci != b.qci || a.tlc != b.tlc || a.corrections != b.corrections ||
      a.stored_views != b.stored_views) {
    return "counts (QCI, TLC, corrections, stored views)";
  }
  if (!Same(a.aic, b.aic) || !Same(a.gca, b.gca) || !Same(a.apa, b.apa)) {
    return "AIC/GCA/APA: " + Bits(a.aic) + "/" + Bits(a.gca) + "/" +
           Bits(a.apa) + " vs " + Bits(b.aic) + "/" + Bits(b.gca) + "/" +
           Bits(b.apa);
  }
  return std::nullopt;
}

}  // namespace engram::eval
