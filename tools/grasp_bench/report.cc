#include "tools/grasp_bench/report.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <vector>

namespace engram::grasp_bench {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

// The paper's success rates (docs/design.md section 9), percent, per method
// and round.
double PaperRate(GraspMethod method, int round) {
  switch (method) {
    case GraspMethod::kNoAffordance:
      return round == 1 ? 58.0 : 65.0;
    case GraspMethod::kShafii2016:
      return round == 1 ? 55.0 : 70.0;
    case GraspMethod::kEngram:
      return round == 1 ? 65.0 : 96.0;
  }
  return 0.0;
}

const std::vector<GraspOutcome>& Failures() {
  static const std::vector<GraspOutcome> f = {
      GraspOutcome::kNoTemplate,  GraspOutcome::kUnknownAffordance,
      GraspOutcome::kUnreachable, GraspOutcome::kCollision,
      GraspOutcome::kMissed,      GraspOutcome::kSlipped};
  return f;
}

// One letter per failure, for the per-object table.
char Letter(GraspOutcome o) {
  switch (o) {
    case GraspOutcome::kSuccess:
      return '+';
    case GraspOutcome::kNoTemplate:
      return 'T';
    case GraspOutcome::kUnknownAffordance:
      return 'U';
    case GraspOutcome::kUnreachable:
      return 'R';
    case GraspOutcome::kCollision:
      return 'C';
    case GraspOutcome::kMissed:
      return 'M';
    case GraspOutcome::kSlipped:
      return 'S';
  }
  return '?';
}

std::string Fixed(double v, int digits = 1) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.*f", digits, v);
  return text;
}

nlohmann::json PoseJson(const perception::Pose& p) {
  const auto a = perception::PoseToArray(p);
  return nlohmann::json(std::vector<double>(a.begin(), a.end()));
}

// Monotone chain convex hull of 2-D points, counter-clockwise.
std::vector<Vector2d> Hull(std::vector<Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Vector2d& a, const Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  std::vector<Vector2d> h(2 * p.size());
  size_t k = 0;
  auto cross = [](const Vector2d& o, const Vector2d& a, const Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// The gripper's boxes (palm, two pads) as corner sets in W.
std::vector<std::array<Vector3d, 8>> GripperBoxes(const perception::Pose& X_WG,
                                                  double opening,
                                                  const GripperParams& g) {
  const Eigen::Isometry3d X = X_WG.ToIsometry();
  std::vector<std::pair<Vector3d, Vector3d>> boxes;  // centre, half extents
  boxes.push_back(
      {Vector3d(0, 0, g.tcp_to_tip - g.finger_length - g.palm_half_extents.z()),
       g.palm_half_extents});
  const Vector3d pad_half(0.5 * g.finger_width, 0.5 * g.finger_thickness,
                          0.5 * g.finger_length);
  for (double s : {1.0, -1.0}) {
    boxes.push_back({Vector3d(0, s * (0.5 * opening + pad_half.y()),
                              g.tcp_to_tip - pad_half.z()),
                     pad_half});
  }
  std::vector<std::array<Vector3d, 8>> out;
  for (const auto& [c, h] : boxes) {
    std::array<Vector3d, 8> corners;
    for (int i = 0; i < 8; ++i) {
      corners[static_cast<size_t>(i)] =
          X * (c + Vector3d((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                            (i & 4) ? h.z() : -h.z()));
    }
    out.push_back(corners);
  }
  return out;
}

}  // namespace

std::string SummaryMarkdown(const BenchmarkResult& result,
                            const BenchmarkParams& params) {
  std::ostringstream md;
  // Success per method and round.
  std::map<std::pair<int, GraspMethod>, std::pair<int, int>> rate;
  std::map<std::pair<int, GraspMethod>, std::map<GraspOutcome, int>> reasons;
  // Per object: outcomes per (round, method), and whether every trial
  // succeeded.
  std::map<int, std::string> names;
  std::map<int, std::map<std::pair<int, GraspMethod>, std::string>> outcomes;
  for (const TrialRecord& t : result.trials) {
    auto& r = rate[{t.round, t.method}];
    ++r.second;
    if (t.outcome == GraspOutcome::kSuccess) ++r.first;
    ++reasons[{t.round, t.method}][t.outcome];
    names[t.object] = t.object_name;
    outcomes[t.object][{t.round, t.method}] += Letter(t.outcome);
  }
  md << "| method | round | taught | success | rate | paper | objects "
        "always grasped |\n|---|---|---|---|---|---|---|\n";
  for (int round = 1; round <= params.rounds; ++round) {
    const size_t taught = round == 1 ? params.round_one_taught.size()
                                     : params.round_one_taught.size() +
                                           params.round_two_taught.size();
    for (GraspMethod m : params.methods) {
      const auto& r = rate[{round, m}];
      int always = 0;
      for (const auto& [object, per] : outcomes) {
        auto it = per.find({round, m});
        if (it != per.end() &&
            it->second.find_first_not_of('+') == std::string::npos) {
          ++always;
        }
      }
      md << "| " << GraspMethodName(m) << " | " << round << " | " << taught
         << " | " << r.first << "/" << r.second << " | "
         << Fixed(r.second ? 100.0 * r.first / r.second : 0.0) << "% | "
         << Fixed(PaperRate(m, round), 0) << "% | " << always << "/"
         << outcomes.size() << " |\n";
    }
  }
  md << "\nFailure reasons (trials):\n\n| method | round |";
  for (GraspOutcome o : Failures()) md << " " << GraspOutcomeName(o) << " |";
  md << "\n|---|---|";
  for (size_t i = 0; i < Failures().size(); ++i) md << "---|";
  md << "\n";
  for (int round = 1; round <= params.rounds; ++round) {
    for (GraspMethod m : params.methods) {
      md << "| " << GraspMethodName(m) << " | " << round << " |";
      for (GraspOutcome o : Failures()) {
        md << " " << reasons[{round, m}][o] << " |";
      }
      md << "\n";
    }
  }
  md << "\nPer object (one letter per trial: + success, T no template, U "
        "Unknown affordance, R unreachable, C collision, M missed, S "
        "slipped):\n\n| # | object |";
  for (int round = 1; round <= params.rounds; ++round) {
    for (GraspMethod m : params.methods) {
      md << " " << GraspMethodName(m) << " r" << round << " |";
    }
  }
  md << "\n|---|---|";
  for (int round = 1; round <= params.rounds; ++round) {
    for (size_t i = 0; i < params.methods.size(); ++i) md << "---|";
  }
  md << "\n";
  for (const auto& [object, per] : outcomes) {
    md << "| " << object << " | " << names[object] << " |";
    for (int round = 1; round <= params.rounds; ++round) {
      for (GraspMethod m : params.methods) {
        auto it = per.find({round, m});
        md << " `" << (it == per.end() ? "" : it->second) << "` |";
      }
    }
    md << "\n";
  }
  md << "\nTaught (demonstrations found by search in the simulator):\n\n"
        "| round | object | pose | affordance | grasp | tries | view points "
        "|\n|---|---|---|---|---|---|---|\n";
  for (const TeachRecord& t : result.teaching) {
    md << "| " << t.round << " | " << t.object << " " << t.object_name << " | "
       << t.pose << " | " << t.affordance << " | "
       << (t.taught ? t.grasp.kind : "none: " + t.detail) << " | " << t.attempts
       << " | " << t.view_points << " |\n";
  }
  return md.str();
}

std::string ResultJson(const BenchmarkResult& result,
                       const BenchmarkParams& params) {
  nlohmann::json j;
  j["seed"] = params.seed;
  j["wall_seconds"] = result.wall_seconds;
  j["simulated_seconds"] = result.simulated_seconds;
  j["teaching"] = nlohmann::json::array();
  for (const TeachRecord& t : result.teaching) {
    nlohmann::json r;
    r["round"] = t.round;
    r["object"] = t.object;
    r["object_name"] = t.object_name;
    r["pose"] = t.pose;
    r["affordance"] = t.affordance;
    r["taught"] = t.taught;
    r["detail"] = t.detail;
    r["kind"] = t.grasp.kind;
    r["X_WG"] = PoseJson(t.grasp.X_WG);
    r["attempts"] = t.attempts;
    r["view_points"] = t.view_points;
    j["teaching"].push_back(r);
  }
  j["trials"] = nlohmann::json::array();
  for (const TrialRecord& t : result.trials) {
    nlohmann::json r;
    r["round"] = t.round;
    r["method"] = std::string(GraspMethodName(t.method));
    r["object"] = t.object;
    r["object_name"] = t.object_name;
    r["source"] = t.source;
    r["trial"] = t.trial;
    r["pose"] = t.pose;
    r["X_WO"] = PoseJson(t.X_WO);
    r["view_points"] = t.view_points;
    r["outcome"] = std::string(GraspOutcomeName(t.outcome));
    r["detail"] = t.detail;
    r["affordance"] = t.affordance;
    r["affordance_distance"] = t.affordance_distance;
    r["nearest_affordance"] = t.nearest_affordance;
    r["candidate"] = t.candidate;
    r["score"] = t.score;
    r["template_id"] = t.template_id;
    r["X_WG"] = PoseJson(t.X_WG);
    r["object_rise"] = t.execution.object_rise;
    r["max_table_force"] = t.execution.max_table_force;
    j["trials"].push_back(r);
  }
  return j.dump(1);
}

std::string GraspSvg(const perception::PointCloud& view,
                     const perception::Pose& X_WG, double opening,
                     const GripperParams& gripper, const std::string& title) {
  // Both panels share one scale: the extent of the points and the gripper.
  const auto boxes = GripperBoxes(X_WG, opening, gripper);
  Eigen::AlignedBox3d bounds;
  for (const Vector3d& p : view.points) bounds.extend(p);
  for (const auto& b : boxes) {
    for (const Vector3d& c : b) bounds.extend(c);
  }
  bounds.extend(Vector3d(bounds.min().x(), bounds.min().y(), 0.0));
  const double span = std::max(
      {bounds.sizes().x(), bounds.sizes().y(), bounds.sizes().z(), 0.05});
  const double panel = 300.0, margin = 20.0;
  const double scale = (panel - 2 * margin) / span;
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << 2 * panel
      << "\" height=\"" << panel + 30
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"10\" y=\"18\">" << title << "</text>\n";
  // Panel 0: top view (x right, y up); panel 1: side view (x right, z up).
  for (int panel_index = 0; panel_index < 2; ++panel_index) {
    const double ox = panel_index * panel;
    const double oy = 30.0;
    auto map = [&](const Vector3d& p) {
      const double u = (p.x() - bounds.min().x()) * scale + margin + ox;
      const double v = panel_index == 0 ? p.y() : p.z();
      const double v_min =
          panel_index == 0 ? bounds.min().y() : bounds.min().z();
      return Vector2d(u, oy + panel - margin - (v - v_min) * scale);
    };
    svg << "<text x=\"" << ox + 10 << "\" y=\"" << oy + 14 << "\">"
        << (panel_index == 0 ? "top (x, y)" : "side (x, z)") << "</text>\n";
    if (panel_index == 1) {
      const Vector2d a = map(Vector3d(bounds.min().x(), 0, 0.0));
      const Vector2d b = map(Vector3d(bounds.max().x(), 0, 0.0));
      svg << "<line x1=\"" << a.x() << "\" y1=\"" << a.y() << "\" x2=\""
          << b.x() << "\" y2=\"" << b.y()
          << "\" stroke=\"#8b6b4a\" stroke-width=\"2\"/>\n";
    }
    // The gripper under the points, so that a top grasp does not hide the
    // object.
    for (size_t b = 0; b < boxes.size(); ++b) {
      std::vector<Vector2d> projected;
      for (const Vector3d& c : boxes[b]) projected.push_back(map(c));
      svg << "<polygon fill=\"" << (b == 0 ? "#555" : "#111")
          << "\" fill-opacity=\"0.3\" stroke=\"black\" points=\"";
      for (const Vector2d& q : Hull(projected)) {
        svg << Fixed(q.x()) << "," << Fixed(q.y()) << " ";
      }
      svg << "\"/>\n";
    }
    const size_t stride = std::max<size_t>(1, view.size() / 400);
    for (size_t i = 0; i < view.size(); i += stride) {
      const Vector2d q = map(view.points[i]);
      svg << "<circle cx=\"" << Fixed(q.x()) << "\" cy=\"" << Fixed(q.y())
          << "\" r=\"1\" fill=\"#2a6fb0\"/>\n";
    }
  }
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace engram::grasp_bench
