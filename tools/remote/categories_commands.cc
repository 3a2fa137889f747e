// The category commands of remote mode: ask (ask-category), teach and
// correct (teach-category, correct-category), categories (the list, or one
// category's views) and forget (delete a category; admin).
#include <cstdio>

#include "tools/remote/remote_commands.h"

namespace engram::tools::remote {
namespace {

constexpr const char* kAskUsage =
    "usage: engram --server URL ask FILE... [--table-normal x,y,z] [--top N]\n"
    "       [--frame F]\n"
    "ask-category: the category (or Unknown with the nearest one), its\n"
    "confidence (the probability that the answer is right) and posterior,\n"
    "the N best, and the affordance\n"
    "of each view (POST /v1/recognize).\n";

constexpr const char* kTeachUsage =
    "usage: engram --server URL teach --category NAME FILE... [--frame F]\n"
    "teach-category: every view in FILE... (.pcd, .ply, .txt) is a NAME\n"
    "(created if new). `correct` is the same, marked as corrections.\n";

constexpr const char* kCategoriesUsage =
    "usage: engram --server URL categories [NAME]\n"
    "The categories with their view and correction counts, or one category's\n"
    "views (who taught each, when, which were corrections).\n";

constexpr const char* kForgetUsage =
    "usage: engram --server URL forget --category NAME\n"
    "Deletes a category and its views (admin tokens only).\n";

int TeachOrCorrect(Context& ctx, const Args& args, bool correction) {
  Parsed p = ParseFlags(ctx, kTeachUsage, args, {"category"});
  if (p.exit) return *p.exit;
  const Flags& flags = *p.flags;
  const std::string category = flags.GetOr("category", "");
  if (category.empty()) {
    return UsageError(ctx, "--category NAME is required", kTeachUsage);
  }
  if (flags.positional().empty()) {
    return UsageError(ctx, "give at least one FILE", kTeachUsage);
  }
  return ForEachFile(
      ctx, flags.positional(), flags.GetOr("frame", "world"),
      [&](const api::WireCloud& cloud) {
        api::TeachViewRequest r;
        r.cloud = cloud;
        r.correction = correction;
        return ctx.client->TeachView(category, r);
      },
      [&](const std::string& file, const api::TeachViewResponse& r) {
        std::printf("%s: %s %s (view %lld; %s has %llu views%s)\n",
                    file.c_str(), correction ? "corrected to" : "taught",
                    r.category.c_str(), static_cast<long long>(r.view_id),
                    r.category.c_str(),
                    static_cast<unsigned long long>(r.category_views),
                    r.created_category ? "; new category" : "");
      });
}

// One category's views (GET /v1/categories/NAME).
int ShowCategory(Context& ctx, const std::string& name) {
  return Show(ctx, Await(ctx, ctx.client->GetCategory(name)), "",
              [&](const Json& body) {
                std::printf("%s: %s views, %s corrections\n", name.c_str(),
                            body.value("views", Json()).dump().c_str(),
                            body.value("corrections", Json()).dump().c_str());
                const Json list = body.value("view_list", Json::array());
                for (const Json& v : list) {
                  if (!v.is_object()) continue;
                  std::printf(
                      "  view %s  %s points  by %s at %s%s\n",
                      v.value("id", Json()).dump().c_str(),
                      v.value("points", Json()).dump().c_str(),
                      v.value("taught_by", std::string("?")).c_str(),
                      v.value("taught_at", std::string("?")).c_str(),
                      v.value("correction", false) ? "  (correction)" : "");
                }
              });
}

}  // namespace

int Ask(Context& ctx, const Args& args) {
  Parsed p = ParseFlags(ctx, kAskUsage, args, {"table-normal", "top"});
  if (p.exit) return *p.exit;
  const Flags& flags = *p.flags;
  if (flags.positional().empty()) {
    return UsageError(ctx, "give at least one FILE", kAskUsage);
  }
  auto top = flags.GetInt("top", 5);
  if (!top.ok() || *top < 1 || *top > 100) {
    return UsageError(ctx, "--top must be an integer in 1..100", kAskUsage);
  }
  auto normal = TableNormal(flags);
  if (!normal.ok())
    return UsageError(ctx, normal.status().message(), kAskUsage);
  return ForEachFile(
      ctx, flags.positional(), flags.GetOr("frame", "world"),
      [&](const api::WireCloud& cloud) {
        auto r = ViewRequest<api::RecognizeRequest>(cloud, *normal);
        r.top = static_cast<int>(*top);
        return ctx.client->Recognize(r);
      },
      [&](const std::string& file, const api::RecognizeResponse& r) {
        std::string line = file + ": ";
        if (r.category) {
          const double posterior =
              r.scores.empty() ? 0.0 : r.scores[0].posterior;
          line += *r.category + " (";
          if (!r.known && r.nearest) line += "nearest " + *r.nearest + ", ";
          if (r.confidence) line += "confidence " + Fixed(*r.confidence) + ", ";
          line += "posterior " + Fixed(posterior) + ")";
        } else {
          line += "no category (" + r.reason + ")";
        }
        line += "; affordance " + r.affordance.name;
        if (r.affordance.distance) {
          line += " (distance " + Fixed(*r.affordance.distance) + ")";
        }
        std::printf("%s\n", line.c_str());
        if (r.scores.size() > 1) {
          std::string scores = "  top:";
          for (const api::ScoreWire& s : r.scores) {
            scores += " " + s.category + " " + Fixed(s.posterior);
          }
          std::printf("%s\n", scores.c_str());
        }
      });
}

int Teach(Context& ctx, const Args& args) {
  return TeachOrCorrect(ctx, args, false);
}

int Correct(Context& ctx, const Args& args) {
  return TeachOrCorrect(ctx, args, true);
}

int Categories(Context& ctx, const Args& args) {
  Parsed p = ParseFlags(ctx, kCategoriesUsage, args, {});
  if (p.exit) return *p.exit;
  const Flags& flags = *p.flags;
  if (flags.positional().size() > 1) {
    return UsageError(ctx, "give at most one NAME", kCategoriesUsage);
  }
  if (flags.positional().size() == 1) {
    return ShowCategory(ctx, flags.positional()[0]);
  }
  return Show(
      ctx, Await(ctx, ctx.client->ListCategories()), "",
      [](const api::CategoryList& list) {
        if (list.categories.empty()) {
          std::printf("no categories yet\n");
          return;
        }
        std::printf("%-32s %8s %12s\n", "category", "views", "corrections");
        for (const api::CategorySummary& c : list.categories) {
          std::printf("%-32s %8llu %12llu\n", c.name.c_str(),
                      static_cast<unsigned long long>(c.views),
                      static_cast<unsigned long long>(c.corrections));
        }
        std::printf("%zu categories, %llu views\n", list.categories.size(),
                    static_cast<unsigned long long>(list.total_views));
      });
}

int Forget(Context& ctx, const Args& args) {
  Parsed p = ParseFlags(ctx, kForgetUsage, args, {"category"});
  if (p.exit) return *p.exit;
  const Flags& flags = *p.flags;
  if (!flags.Has("category") || !flags.positional().empty()) {
    return UsageError(ctx, "give --category NAME", kForgetUsage);
  }
  const std::string name = *flags.Get("category");
  return Show(ctx, Await(ctx, ctx.client->DeleteCategory(name)), "",
              [&](const Json& body) {
                std::printf("deleted %s (%s views)\n", name.c_str(),
                            body.value("views_removed", Json()).dump().c_str());
              });
}

}  // namespace engram::tools::remote
