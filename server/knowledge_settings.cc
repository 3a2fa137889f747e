#include "server/knowledge_settings.h"

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/flags.h"
#include "models/affordance_memory.h"
#include "models/category_model.h"
#include "perception/good.h"

namespace engram::server {
namespace {

constexpr const char* kSystemActor = "engramd";

// Bumped when a sign rule's name comes to mean a different computation;
// Open maps older knowledge bases to the rule their descriptors were made
// with. 2: table-frame "third_moment" signs by the more skewed in-plane axis.
constexpr char kSignRuleVersion[] = "2";

// A double as stored: the shortest text that reads back to the same value.
std::string DoubleText(double v) {
  char text[32];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, v);
    if (std::strtod(text, nullptr) == v) break;
  }
  return text;
}

StatusOr<double> ParsePositive(const std::string& text) {
  ASSIGN_OR_RETURN(const double v, ParseDouble(text));
  if (!(v > 0)) {
    return InvalidArgumentError("'" + text + "' is not a positive number");
  }
  return v;
}

// One learner setting: its key, the flag that chooses it, how it reads
// from and writes into the options.
struct LearnerSetting {
  const char* key;
  const char* flag;
  std::function<std::string(const ServiceOptions&)> text;
  std::function<Status(const std::string&, ServiceOptions*)> parse;
};

const std::vector<LearnerSetting>& LearnerSettings() {
  static const std::vector<LearnerSetting>* const kSettings =
      new std::vector<LearnerSetting>{
          {"category.count_mode", "count-mode",
           [](const ServiceOptions& o) {
             return std::string(models::CountModeName(o.category.count_mode));
           },
           [](const std::string& t, ServiceOptions* o) -> Status {
             ASSIGN_OR_RETURN(o->category.count_mode,
                              models::ParseCountMode(t));
             return OkStatus();
           }},
          {"category.scaled_mass", "scaled-mass",
           [](const ServiceOptions& o) {
             return DoubleText(o.category.scaled_mass);
           },
           [](const std::string& t, ServiceOptions* o) -> Status {
             ASSIGN_OR_RETURN(o->category.scaled_mass, ParsePositive(t));
             return OkStatus();
           }},
          {"affordance.unknown_rule", "unknown-threshold",
           [](const ServiceOptions& o) {
             return std::string(
                 models::UnknownRuleName(o.affordance.unknown_rule));
           },
           [](const std::string& t, ServiceOptions* o) -> Status {
             ASSIGN_OR_RETURN(o->affordance.unknown_rule,
                              models::ParseUnknownRule(t));
             return OkStatus();
           }},
          {"affordance.unknown_threshold", "unknown-threshold",
           [](const ServiceOptions& o) {
             return DoubleText(o.affordance.unknown_threshold);
           },
           [](const std::string& t, ServiceOptions* o) -> Status {
             ASSIGN_OR_RETURN(o->affordance.unknown_threshold,
                              ParsePositive(t));
             return OkStatus();
           }},
          {"affordance.relative_threshold", "relative-threshold",
           [](const ServiceOptions& o) {
             return DoubleText(o.affordance.relative_threshold);
           },
           [](const std::string& t, ServiceOptions* o) -> Status {
             ASSIGN_OR_RETURN(o->affordance.relative_threshold,
                              ParsePositive(t));
             return OkStatus();
           }},
      };
  return *kSettings;
}

Status Disagrees(const char* key, const char* flag, const std::string& stored,
                 const std::string& chosen) {
  return FailedPreconditionError(
      std::string("setting ") + key + ": the knowledge base has '" + stored +
      "' and --" + flag + " says '" + chosen +
      "'; a knowledge base keeps the settings it was made with, so that "
      "every engramd serving it answers alike: start without --" +
      flag +
      ", or copy the knowledge into a new knowledge base (engram "
      "knowledge copy) made with the new setting");
}

// The GOOD settings: good.bins and good.sign_rule.
Status ResolveGood(storage::KnowledgeStore* store,
                   const ServiceOptions& options, ServiceOptions* out) {
  ServiceOptions& effective = *out;
  // The knowledge base's own GOOD parameters win over the configured ones.
  ASSIGN_OR_RETURN(std::optional<std::string> bins,
                   store->GetSetting("good.bins"));
  ASSIGN_OR_RETURN(std::optional<std::string> sign,
                   store->GetSetting("good.sign_rule"));
  if (bins && sign) {
    char* end = nullptr;
    const long b = std::strtol(bins->c_str(), &end, 10);
    if (end == bins->c_str() || *end != '\0' || b < 1 ||
        b > perception::kMaxGoodBins) {
      return DataLossError("stored setting good.bins '" + *bins +
                           "' is not a bin count");
    }
    StatusOr<perception::SignRule> rule = perception::ParseSignRule(*sign);
    if (!rule.ok()) {
      return DataLossError("stored setting good.sign_rule: " +
                           rule.status().message());
    }
    if (options.chosen.count("bins") > 0 && b != options.good.bins) {
      return Disagrees("good.bins", "bins", *bins,
                       std::to_string(options.good.bins));
    }
    effective.good.bins = static_cast<int>(b);
    effective.good.sign_rule = *rule;
    // Knowledge bases written before the table-frame sign rule was fixed
    // (no good.sign_rule_version) hold table-frame descriptors made with
    // the X-only third moment, which "third_moment" meant then: they keep
    // that rule, so that every stored descriptor and every new query agree
    // and a restart changes no answer.
    ASSIGN_OR_RETURN(std::optional<std::string> version,
                     store->GetSetting("good.sign_rule_version"));
    if (!version) {
      if (effective.good.sign_rule == perception::SignRule::kThirdMoment) {
        effective.good.sign_rule = perception::SignRule::kThirdMomentX;
        RETURN_IF_ERROR(store->PutSetting(
            "good.sign_rule",
            std::string(perception::SignRuleName(effective.good.sign_rule)),
            kSystemActor));
      }
      RETURN_IF_ERROR(store->PutSetting("good.sign_rule_version",
                                        kSignRuleVersion, kSystemActor));
    }
  } else {
    RETURN_IF_ERROR(store->PutSetting(
        "good.bins", std::to_string(options.good.bins), kSystemActor));
    RETURN_IF_ERROR(store->PutSetting(
        "good.sign_rule",
        std::string(perception::SignRuleName(options.good.sign_rule)),
        kSystemActor));
    RETURN_IF_ERROR(store->PutSetting("good.sign_rule_version",
                                      kSignRuleVersion, kSystemActor));
  }
  return OkStatus();
}

}  // namespace

StatusOr<ServiceOptions> SettingsOfKnowledgeBase(
    storage::KnowledgeStore* store, const ServiceOptions& options) {
  ServiceOptions effective = options;
  RETURN_IF_ERROR(ResolveGood(store, options, &effective));
  for (const LearnerSetting& s : LearnerSettings()) {
    ASSIGN_OR_RETURN(std::optional<std::string> stored,
                     store->GetSetting(s.key));
    const std::string configured = s.text(options);
    if (!stored) {
      RETURN_IF_ERROR(store->PutSetting(s.key, configured, kSystemActor));
      continue;
    }
    if (options.chosen.count(s.flag) > 0 && *stored != configured) {
      return Disagrees(s.key, s.flag, *stored, configured);
    }
    if (Status parsed = s.parse(*stored, &effective); !parsed.ok()) {
      return DataLossError(std::string("stored setting ") + s.key + ": " +
                           parsed.message());
    }
  }
  RETURN_IF_ERROR(models::ValidateParams(effective.category));
  RETURN_IF_ERROR(models::ValidateParams(effective.affordance));
  return effective;
}

}  // namespace engram::server
