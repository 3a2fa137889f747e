#include "tools/eval/affordance_threshold.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "common/random.h"
#include "perception/cloud_io.h"
#include "tools/eval/view_index.h"

namespace engram::eval {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct LabelledView {
  size_t category = 0;
  std::string instance;
  // The stable pose ("upright", ...) and the view's number within it (or,
  // without "view" in the ground truth, -1: path order decides).
  std::string pose;
  long long view = -1;
  size_t affordance = 0;
  std::vector<float> descriptor;
};

StatusOr<LabelledView> LoadView(const std::string& pcd, size_t category,
                                std::map<std::string, size_t>& affordances,
                                std::mutex& mutex,
                                const perception::GoodParams& good) {
  const fs::path truth = fs::path(pcd).replace_extension(".json");
  std::ifstream in(truth);
  if (!in) return InvalidArgumentError(truth.string() + ": no ground truth");
  const json gt = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (gt.is_discarded() || !gt.contains("affordance") ||
      !gt["affordance"].is_string() || !gt.contains("instance") ||
      !gt["instance"].is_string() || !gt.contains("table_normal") ||
      !gt["table_normal"].is_array() || gt["table_normal"].size() != 3) {
    return InvalidArgumentError(
        truth.string() +
        ": needs string /affordance, string /instance, /table_normal [x,y,z]");
  }
  Eigen::Vector3d normal;
  for (int i = 0; i < 3; ++i) {
    if (!gt["table_normal"][static_cast<size_t>(i)].is_number()) {
      return InvalidArgumentError(truth.string() +
                                  ": /table_normal must hold numbers");
    }
    normal[i] = gt["table_normal"][static_cast<size_t>(i)].get<double>();
  }
  ASSIGN_OR_RETURN(auto loaded, perception::ReadPointCloudFile(pcd));
  ASSIGN_OR_RETURN(auto d,
                   perception::ComputeTableGood(loaded.cloud, normal, good));
  LabelledView view;
  view.category = category;
  view.instance = gt["instance"].get<std::string>();
  if (gt.contains("pose") && gt["pose"].is_string()) {
    view.pose = gt["pose"].get<std::string>();
  }
  if (gt.contains("view") && gt["view"].is_number_integer()) {
    view.view = gt["view"].get<long long>();
  }
  view.descriptor = std::move(d.histogram);
  std::lock_guard<std::mutex> lock(mutex);
  view.affordance =
      affordances
          .emplace(gt["affordance"].get<std::string>(), affordances.size())
          .first->second;
  return view;
}

// For one query: the smallest distance to a stored view of each affordance.
std::vector<double> MinDistancePerAffordance(
    const std::vector<float>& q, const std::vector<const LabelledView*>& memory,
    size_t affordances) {
  std::vector<double> best(affordances,
                           std::numeric_limits<double>::infinity());
  for (const LabelledView* m : memory) {
    double d = 0;
    const double bound = best[m->affordance];
    for (size_t j = 0; j < q.size() && d < bound; ++j) {
      const double e = static_cast<double>(q[j]) - m->descriptor[j];
      d += e * e;
    }
    if (d < bound) best[m->affordance] = d;
  }
  for (double& b : best) b = std::sqrt(b);
  return best;
}

struct QueryOutcome {
  double nearest = 0;  // distance to the nearest stored view
  double spread = 0;   // the memory's spread (AffordanceMemory::spread)
  bool nearest_right = false;
  double same = 0;   // nearest of the true affordance (inf if none)
  double other = 0;  // nearest of another affordance
};

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

struct Rates {
  double correct = 0, wrong = 0, unknown = 0, decision = 0;
};

// Runs body(i) for every i in [0, n) on `threads` threads (this one among
// them), each taking the next index when it is free; returns when all ran.
template <typename Body>
void ParallelFor(size_t n, int threads, const Body& body) {
  std::atomic<size_t> next{0};
  auto work = [&]() {
    while (true) {
      const size_t i = next.fetch_add(1);
      if (i >= n) return;
      body(i);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
}

// `relative`: t is a factor of each query's memory spread, not a distance.
Rates RatesAt(const std::vector<QueryOutcome>& qs, double t,
              bool relative = false) {
  Rates r;
  if (qs.empty()) return r;
  for (const auto& q : qs) {
    const bool answered = q.nearest <= (relative ? t * q.spread : t);
    if (answered && q.nearest_right) {
      r.correct += 1;
      r.decision += 1;
    } else if (answered) {
      r.wrong += 1;
    } else {
      r.unknown += 1;
      if (!q.nearest_right) r.decision += 1;
    }
  }
  const double n = static_cast<double>(qs.size());
  r.correct /= n;
  r.wrong /= n;
  r.unknown /= n;
  r.decision /= n;
  return r;
}

}  // namespace

StatusOr<AffordanceStudy> RunAffordanceStudy(
    const std::string& root, const AffordanceStudyParams& params) {
  if (params.splits < 1 || params.splits > 1000) {
    return InvalidArgumentError("splits must be in 1..1000");
  }
  if (params.threads < 1 || params.threads > 256) {
    return InvalidArgumentError("threads must be in 1..256");
  }
  std::vector<double> thresholds = params.thresholds;
  if (thresholds.empty()) {
    for (int i = 1; i <= 75; ++i) thresholds.push_back(0.02 * i);
  }
  ASSIGN_OR_RETURN(const ViewIndex index, IndexViews(root));
  if (index.categories.size() < 4) {
    return InvalidArgumentError("dataset: need at least 4 categories");
  }
  std::vector<LabelledView> views(index.paths.size());
  std::vector<Status> errors(index.paths.size());
  std::map<std::string, size_t> affordance_ids;
  std::mutex mutex;
  std::atomic<size_t> done{0};
  ParallelFor(views.size(), params.threads, [&](size_t v) {
    auto view = LoadView(index.paths[v], index.category_of[v], affordance_ids,
                         mutex, params.good);
    if (view.ok()) {
      views[v] = *std::move(view);
    } else {
      errors[v] = view.status();
    }
    const size_t d = done.fetch_add(1) + 1;
    if (params.progress) {
      std::lock_guard<std::mutex> lock(mutex);
      params.progress(d, views.size());
    }
  });
  for (const Status& s : errors) RETURN_IF_ERROR(s);
  // Affordance ids in name order, so the output does not depend on threads.
  std::vector<std::string> affordance_names;
  for (const auto& [name, id] : affordance_ids)
    affordance_names.push_back(name);
  std::vector<size_t> remap(affordance_names.size());
  for (size_t i = 0; i < affordance_names.size(); ++i) {
    remap[affordance_ids[affordance_names[i]]] = i;
  }
  for (auto& v : views) v.affordance = remap[v.affordance];

  std::vector<double> factors = params.relative_factors;
  if (factors.empty()) {
    for (int i = 1; i <= 80; ++i) factors.push_back(0.05 * i);
  }
  // Two regimes of teaching: every view of the stored instances (~1,100
  // views), and one view per stored (instance, pose), as the paper's
  // teacher gives. Same queries in both.
  struct Regime {
    std::string name;
    std::vector<QueryOutcome> familiar_all, novel_all;
    std::vector<std::vector<double>> decision_by_split, relative_by_split;
    std::vector<double> spreads;
    std::vector<size_t> memory_sizes;
  };
  std::vector<Regime> regimes(2);
  regimes[0].name = "every view";
  regimes[1].name = "one view per (object, pose)";
  for (Regime& r : regimes) {
    r.decision_by_split.resize(thresholds.size());
    r.relative_by_split.resize(factors.size());
  }
  // The spread of a memory: the median over its views of the distance to
  // the nearest view of another affordance (AffordanceMemory's rule).
  auto spread_of = [&](const std::vector<const LabelledView*>& memory) {
    std::vector<double> nearest_other(memory.size());
    ParallelFor(memory.size(), params.threads, [&](size_t i) {
      double best = std::numeric_limits<double>::infinity();
      for (const LabelledView* m : memory) {
        if (m->affordance == memory[i]->affordance) continue;
        double d = 0;
        for (size_t j = 0; j < m->descriptor.size() && d < best; ++j) {
          const double e =
              static_cast<double>(memory[i]->descriptor[j]) - m->descriptor[j];
          d += e * e;
        }
        best = std::min(best, d);
      }
      nearest_other[i] = best;
    });
    std::vector<double> finite;
    for (double d : nearest_other) {
      if (std::isfinite(d)) finite.push_back(d);
    }
    if (finite.empty()) return 0.0;
    const size_t mid = (finite.size() - 1) / 2;
    std::nth_element(finite.begin(), finite.begin() + static_cast<long>(mid),
                     finite.end());
    return std::sqrt(finite[mid]);
  };
  for (int split = 0; split < params.splits; ++split) {
    Rng rng(params.seed + static_cast<uint64_t>(split));
    std::vector<size_t> order(index.categories.size());
    for (size_t c = 0; c < order.size(); ++c) order[c] = c;
    rng.Shuffle(order);
    std::vector<bool> familiar(order.size(), false);
    for (size_t i = 0; i < order.size() / 2; ++i) familiar[order[i]] = true;
    // Half of each familiar category's instances go to memory.
    std::map<std::string, bool> stored_instance;
    for (size_t c = 0; c < index.categories.size(); ++c) {
      if (!familiar[c]) continue;
      std::vector<std::string> instances;
      for (size_t v : index.views_of[c]) instances.push_back(views[v].instance);
      std::sort(instances.begin(), instances.end());
      instances.erase(std::unique(instances.begin(), instances.end()),
                      instances.end());
      rng.Shuffle(instances);
      const size_t keep = std::max<size_t>(1, instances.size() / 2);
      for (size_t i = 0; i < instances.size(); ++i) {
        stored_instance[instances[i]] = i < keep;
      }
    }
    std::vector<const LabelledView*> memory_all, memory_few;
    std::map<std::pair<std::string, std::string>, const LabelledView*> first;
    std::vector<const LabelledView*> queries;
    std::vector<bool> query_familiar;
    for (const LabelledView& v : views) {
      if (familiar[v.category] && stored_instance[v.instance]) {
        memory_all.push_back(&v);
        const LabelledView*& f = first[{v.instance, v.pose}];
        if (f == nullptr || (v.view >= 0 && v.view < f->view)) f = &v;
      } else {
        queries.push_back(&v);
        query_familiar.push_back(familiar[v.category]);
      }
    }
    for (const auto& [key, v] : first) memory_few.push_back(v);
    for (size_t regime = 0; regime < regimes.size(); ++regime) {
      Regime& R = regimes[regime];
      const std::vector<const LabelledView*>& memory =
          regime == 0 ? memory_all : memory_few;
      const double spread = spread_of(memory);
      R.spreads.push_back(spread);
      R.memory_sizes.push_back(memory.size());
      std::vector<QueryOutcome> outcomes(queries.size());
      ParallelFor(queries.size(), params.threads, [&](size_t i) {
        const auto best = MinDistancePerAffordance(
            queries[i]->descriptor, memory, affordance_names.size());
        QueryOutcome& o = outcomes[i];
        const size_t truth = queries[i]->affordance;
        o.same = best[truth];
        o.other = std::numeric_limits<double>::infinity();
        for (size_t a = 0; a < best.size(); ++a) {
          if (a != truth) o.other = std::min(o.other, best[a]);
        }
        o.nearest = std::min(o.same, o.other);
        o.nearest_right = o.same <= o.other;
        o.spread = spread;
      });
      std::vector<QueryOutcome> fam, nov;
      for (size_t i = 0; i < outcomes.size(); ++i) {
        (query_familiar[i] ? fam : nov).push_back(outcomes[i]);
      }
      for (size_t t = 0; t < thresholds.size(); ++t) {
        R.decision_by_split[t].push_back(
            0.5 * (RatesAt(fam, thresholds[t]).decision +
                   RatesAt(nov, thresholds[t]).decision));
      }
      for (size_t f = 0; f < factors.size(); ++f) {
        R.relative_by_split[f].push_back(
            0.5 * (RatesAt(fam, factors[f], true).decision +
                   RatesAt(nov, factors[f], true).decision));
      }
      R.familiar_all.insert(R.familiar_all.end(), fam.begin(), fam.end());
      R.novel_all.insert(R.novel_all.end(), nov.begin(), nov.end());
    }
  }
  auto mean_of = [](const std::vector<std::vector<double>>& by_split) {
    std::vector<double> out(by_split.size());
    for (size_t t = 0; t < by_split.size(); ++t) {
      double s = 0;
      for (double d : by_split[t]) s += d;
      out[t] = s / static_cast<double>(by_split[t].size());
    }
    return out;
  };
  auto argmax = [](const std::vector<double>& v) {
    size_t best = 0;
    for (size_t i = 1; i < v.size(); ++i) {
      if (v[i] > v[best]) best = i;
    }
    return best;
  };
  const std::vector<QueryOutcome>& familiar_all = regimes[0].familiar_all;
  const std::vector<QueryOutcome>& novel_all = regimes[0].novel_all;
  const std::vector<double> mean_decision =
      mean_of(regimes[0].decision_by_split);
  const size_t best_t = argmax(mean_decision);
  AffordanceStudy study;
  study.recommended_threshold = thresholds[best_t];

  auto distances = [](const std::vector<QueryOutcome>& qs, bool right_only,
                      bool wrong_only, int which) {
    std::vector<double> d;
    for (const auto& q : qs) {
      if (right_only && !q.nearest_right) continue;
      if (wrong_only && q.nearest_right) continue;
      const double v = which == 0 ? q.nearest : which == 1 ? q.same : q.other;
      if (std::isfinite(v)) d.push_back(v);
    }
    return d;
  };
  std::ostringstream md;
  md << "Views: " << views.size() << " of " << index.categories.size()
     << " categories, " << affordance_names.size()
     << " affordances; table-frame GOOD, " << params.good.bins << " bins; "
     << params.splits << " splits (seed " << params.seed << "+).\n\n";
  md << "Euclidean distances (percentiles 10 / 50 / 90):\n\n"
     << "| queries | n | nearest of the true affordance | nearest of another "
        "affordance | nearest, when its affordance is right | nearest, when "
        "wrong |\n|---|---|---|---|---|---|\n";
  auto row = [&](const std::string& name, const std::vector<QueryOutcome>& qs) {
    auto pct = [](const std::vector<double>& d) {
      return Fixed(Percentile(d, 0.1), 3) + " / " +
             Fixed(Percentile(d, 0.5), 3) + " / " +
             Fixed(Percentile(d, 0.9), 3);
    };
    md << "| " << name << " | " << qs.size() << " | "
       << pct(distances(qs, false, false, 1)) << " | "
       << pct(distances(qs, false, false, 2)) << " | "
       << pct(distances(qs, true, false, 0)) << " | "
       << pct(distances(qs, false, true, 0)) << " |\n";
  };
  row("novel objects of familiar categories", familiar_all);
  row("objects of novel categories", novel_all);
  md << "\nThreshold sweep (rates over all splits; decision = mean of the two "
        "sets' decision accuracy, averaged over splits):\n\n"
     << "| threshold | familiar: correct | familiar: wrong | familiar: "
        "Unknown | novel: correct | novel: wrong | novel: Unknown | decision "
        "|\n|---|---|---|---|---|---|---|---|\n";
  json sweep = json::array();
  for (size_t t = 0; t < thresholds.size(); ++t) {
    const Rates f = RatesAt(familiar_all, thresholds[t]);
    const Rates n = RatesAt(novel_all, thresholds[t]);
    sweep.push_back(
        {{"threshold", thresholds[t]},
         {"familiar",
          {{"correct", f.correct}, {"wrong", f.wrong}, {"unknown", f.unknown}}},
         {"novel",
          {{"correct", n.correct}, {"wrong", n.wrong}, {"unknown", n.unknown}}},
         {"decision", mean_decision[t]}});
    if (t % 5 != 4 && t != best_t) continue;
    md << "| " << Fixed(thresholds[t], 2) << (t == best_t ? " (best)" : "")
       << " | " << Fixed(f.correct, 3) << " | " << Fixed(f.wrong, 3) << " | "
       << Fixed(f.unknown, 3) << " | " << Fixed(n.correct, 3) << " | "
       << Fixed(n.wrong, 3) << " | " << Fixed(n.unknown, 3) << " | "
       << Fixed(mean_decision[t], 3) << " |\n";
  }
  md << "\nRecommended unknown_threshold: " << Fixed(thresholds[best_t], 2)
     << " (decision accuracy " << Fixed(mean_decision[best_t], 3) << ").\n";

  // Both regimes, both rules.
  json regimes_json = json::array();
  md << "\nFew and many taught views: a fixed threshold against the "
        "relative rule (threshold = factor x spread; spread = median over the "
        "stored views of the distance to the nearest stored view of another "
        "affordance). Decision accuracy (mean of the two query sets, averaged "
        "over splits):\n\n";
  for (const Regime& R : regimes) {
    const std::vector<double> absolute = mean_of(R.decision_by_split);
    const std::vector<double> relative = mean_of(R.relative_by_split);
    const size_t ba = argmax(absolute), br = argmax(relative);
    double spread = 0, size = 0;
    for (size_t i = 0; i < R.spreads.size(); ++i) {
      spread += R.spreads[i];
      size += static_cast<double>(R.memory_sizes[i]);
    }
    spread /= static_cast<double>(R.spreads.size());
    size /= static_cast<double>(R.spreads.size());
    md << "- " << R.name << ": " << Fixed(size, 0) << " stored views, spread "
       << Fixed(spread, 3) << "; best fixed threshold "
       << Fixed(thresholds[ba], 2) << " (" << Fixed(absolute[ba], 3)
       << "), best factor " << Fixed(factors[br], 2) << " ("
       << Fixed(relative[br], 3) << ")\n";
    json abs_sweep = json::array(), rel_sweep = json::array();
    for (size_t t = 0; t < thresholds.size(); ++t) {
      const Rates f = RatesAt(R.familiar_all, thresholds[t]);
      const Rates n = RatesAt(R.novel_all, thresholds[t]);
      abs_sweep.push_back({{"threshold", thresholds[t]},
                           {"decision", absolute[t]},
                           {"familiar_unknown", f.unknown},
                           {"novel_wrong", n.wrong},
                           {"novel_unknown", n.unknown}});
    }
    for (size_t t = 0; t < factors.size(); ++t) {
      const Rates f = RatesAt(R.familiar_all, factors[t], true);
      const Rates n = RatesAt(R.novel_all, factors[t], true);
      rel_sweep.push_back({{"factor", factors[t]},
                           {"decision", relative[t]},
                           {"familiar_correct", f.correct},
                           {"familiar_unknown", f.unknown},
                           {"novel_wrong", n.wrong},
                           {"novel_unknown", n.unknown}});
    }
    regimes_json.push_back({{"regime", R.name},
                            {"stored_views", size},
                            {"spread", spread},
                            {"best_threshold", thresholds[ba]},
                            {"best_factor", factors[br]},
                            {"absolute", abs_sweep},
                            {"relative", rel_sweep}});
  }
  // One table of the two regimes side by side: a row for every `stride`-th
  // cut (from `first`) with each regime's mean decision rate (over the
  // splits, from `by_split`) and its familiar-Unknown and novel-wrong rates.
  auto sweep_table = [&](const char* header, const std::vector<double>& cuts,
                         size_t stride, size_t first, bool relative,
                         std::vector<std::vector<double>> Regime::*by_split) {
    md << header;
    std::vector<std::vector<double>> means;
    for (const Regime& R : regimes) means.push_back(mean_of(R.*by_split));
    for (size_t t = 0; t < cuts.size(); ++t) {
      if (t % stride != first) continue;
      md << "| " << Fixed(cuts[t], 2);
      for (size_t r = 0; r < regimes.size(); ++r) {
        const Rates f = RatesAt(regimes[r].familiar_all, cuts[t], relative);
        const Rates n = RatesAt(regimes[r].novel_all, cuts[t], relative);
        md << " | " << Fixed(means[r][t], 3) << " / " << Fixed(f.unknown, 3)
           << " / " << Fixed(n.wrong, 3);
      }
      md << " |\n";
    }
  };
  sweep_table(
      "\n| factor | every view: decision / familiar Unknown / novel wrong "
      "| one view per pose: decision / familiar Unknown / novel wrong "
      "|\n|---|---|---|\n",
      factors, 2, 1, true, &Regime::relative_by_split);
  sweep_table(
      "\n| threshold | every view: decision / familiar Unknown / novel "
      "wrong | one view per pose: decision / familiar Unknown / novel wrong "
      "|\n|---|---|---|\n",
      thresholds, 5, 4, false, &Regime::decision_by_split);
  study.markdown = md.str();
  study.json = json{{"views", views.size()},
                    {"categories", index.categories.size()},
                    {"affordances", affordance_names},
                    {"splits", params.splits},
                    {"seed", params.seed},
                    {"bins", params.good.bins},
                    {"recommended_threshold", thresholds[best_t]},
                    {"sweep", sweep},
                    {"regimes", regimes_json}}
                   .dump(2) +
               "\n";
  return study;
}

}  // namespace engram::eval
