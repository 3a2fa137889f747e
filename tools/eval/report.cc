#include "tools/eval/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

namespace engram::eval {
namespace {

using nlohmann::json;

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

}  // namespace

std::string FormatFixed(double v, int digits) { return Fixed(v, digits); }

namespace {

std::string PlusMinus(const MeanStd& m, int digits) {
  return Fixed(m.mean, digits) + " ± " + Fixed(m.std, digits);
}

std::string StopText(const ExperimentSummary& s) {
  std::string out;
  if (s.lack_of_data > 0) {
    out += "lack of data " + std::to_string(s.lack_of_data) + "/" +
           std::to_string(s.runs);
  }
  if (s.breakpoint > 0) {
    if (!out.empty()) out += ", ";
    out += "breakpoint " + std::to_string(s.breakpoint) + "/" +
           std::to_string(s.runs);
  }
  return out;
}

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// A plot area with axes, in SVG user units.
struct Frame {
  double width = 760, height = 320;
  double left = 56, right = 16, top = 40, bottom = 44;
  double x_max = 1, y_max = 1;
  double X(double x) const {
    return left + (width - left - right) * x / std::max(x_max, 1e-9);
  }
  double Y(double y) const {
    return height - bottom -
           (height - top - bottom) * y / std::max(y_max, 1e-9);
  }
};

// A round step (1, 2, 5 x 10^k) giving about `ticks` ticks up to `max`.
double NiceStep(double max, int ticks) {
  const double raw = max / ticks;
  const double p = std::pow(10.0, std::floor(std::log10(std::max(raw, 1e-9))));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10 * p;
}

void Axes(std::ostringstream& svg, const Frame& f, const std::string& title,
          const std::string& x_label, const std::string& y_label, double y_step,
          int y_digits, int x_digits = 0) {
  svg << "<rect width=\"" << f.width << "\" height=\"" << f.height
      << "\" fill=\"white\"/>\n";
  svg << "<text x=\"" << f.width / 2 << "\" y=\"18\" text-anchor=\"middle\" "
      << "font-size=\"14\">" << Escape(title) << "</text>\n";
  const double x_step = NiceStep(f.x_max, x_digits > 0 ? 5 : 8);
  for (double x = 0; x <= f.x_max + 1e-9; x += x_step) {
    svg << "<line x1=\"" << Fixed(f.X(x), 1) << "\" y1=\"" << Fixed(f.Y(0), 1)
        << "\" x2=\"" << Fixed(f.X(x), 1) << "\" y2=\"" << Fixed(f.Y(0) + 4, 1)
        << "\" stroke=\"black\"/>\n"
        << "<text x=\"" << Fixed(f.X(x), 1) << "\" y=\""
        << Fixed(f.Y(0) + 16, 1) << "\" text-anchor=\"middle\">"
        << Fixed(x, x_digits) << "</text>\n";
  }
  for (double y = 0; y <= f.y_max + 1e-9; y += y_step) {
    svg << "<line x1=\"" << f.left << "\" y1=\"" << Fixed(f.Y(y), 1)
        << "\" x2=\"" << f.width - f.right << "\" y2=\"" << Fixed(f.Y(y), 1)
        << "\" stroke=\"#e4e4e4\"/>\n"
        << "<text x=\"" << f.left - 6 << "\" y=\"" << Fixed(f.Y(y) + 4, 1)
        << "\" text-anchor=\"end\">" << Fixed(y, y_digits) << "</text>\n";
  }
  svg << "<rect x=\"" << f.left << "\" y=\"" << f.top << "\" width=\""
      << f.width - f.left - f.right << "\" height=\""
      << f.height - f.top - f.bottom << "\" fill=\"none\" stroke=\"black\"/>\n";
  svg << "<text x=\"" << (f.left + f.width - f.right) / 2 << "\" y=\""
      << f.height - 8 << "\" text-anchor=\"middle\">" << Escape(x_label)
      << "</text>\n";
  svg << "<text transform=\"translate(14," << (f.top + f.height - f.bottom) / 2
      << ") rotate(-90)\" text-anchor=\"middle\">" << Escape(y_label)
      << "</text>\n";
}

std::string Header(const Frame& f) {
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << f.width
    << "\" height=\"" << f.height << "\" viewBox=\"0 0 " << f.width << " "
    << f.height << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  return s.str();
}

// Keeps a polyline small: at most ~1500 vertices.
size_t Stride(size_t n) { return std::max<size_t>(1, n / 1500); }

const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                          "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
                          "#bcbd22", "#17becf"};

}  // namespace

std::string ExperimentJson(const ExperimentResult& run,
                           const ConfigResult& config,
                           const std::vector<std::string>& view_paths) {
  json j;
  j["descriptor"] = config.descriptor;
  j["learner"] = config.learner;
  j["seed"] = run.seed;
  j["stop_reason"] = std::string(StopReasonName(run.stop));
  j["all_learned"] = run.all_learned;
  j["qci"] = run.qci;
  j["tlc"] = run.tlc;
  j["aic"] = run.aic;
  j["gca"] = run.gca;
  j["apa"] = run.apa;
  j["corrections"] = run.corrections;
  j["stored_views"] = run.stored_views;
  j["category_order"] = run.category_order;
  j["recorded_accuracies"] = run.recorded_accuracies;
  json intros = json::array();
  for (const auto& i : run.introductions) {
    intros.push_back({{"after_asks", i.after_asks},
                      {"category", i.category},
                      {"known_categories", i.known_categories},
                      {"views_taught", i.views_taught}});
  }
  j["introductions"] = intros;
  json its = json::array();
  for (const auto& it : run.iterations) {
    json e = {{"ask", it.ask},
              {"category", it.category},
              {"answer", it.answer},
              {"correct", it.correct},
              {"protocol_accuracy", it.protocol_accuracy},
              {"known_categories", it.known_categories}};
    if (it.view < view_paths.size()) e["view"] = view_paths[it.view];
    its.push_back(std::move(e));
  }
  j["iterations"] = its;
  return j.dump(1) + "\n";
}

std::string SummaryMarkdown(const std::vector<ConfigResult>& configs) {
  std::ostringstream md;
  md << "| descriptor | learner | runs | QCI | ALC | AIC | GCA | APA | stop "
        "reason | all learned | protocol time (s) |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : configs) {
    const ExperimentSummary s = Summarize(c.runs);
    md << "| " << c.descriptor << " | " << c.learner << " | " << s.runs << " | "
       << PlusMinus(s.qci, 1) << " | " << PlusMinus(s.tlc, 2) << " | "
       << PlusMinus(s.aic, 2) << " | " << PlusMinus(s.gca, 3) << " | "
       << PlusMinus(s.apa, 3) << " | " << StopText(s) << " | " << s.all_learned
       << "/" << s.runs << " | " << Fixed(c.protocol_seconds, 2) << " |\n";
  }
  for (const auto& c : configs) {
    const ExperimentSummary s = Summarize(c.runs);
    if (s.probes == 0) continue;
    md << "\n"
       << c.descriptor << " + " << c.learner
       << ": new categories answered Unknown before their introduction: "
       << Fixed(s.probe_unknown_rate, 3) << " (" << s.probes << " probes)\n";
  }
  return md.str();
}

std::string SummaryJson(const std::vector<ConfigResult>& configs) {
  json out = json::array();
  for (const auto& c : configs) {
    const ExperimentSummary s = Summarize(c.runs);
    auto ms = [](const MeanStd& m) {
      return json{{"mean", m.mean}, {"std", m.std}};
    };
    out.push_back({{"descriptor", c.descriptor},
                   {"learner", c.learner},
                   {"runs", s.runs},
                   {"qci", ms(s.qci)},
                   {"alc", ms(s.tlc)},
                   {"aic", ms(s.aic)},
                   {"gca", ms(s.gca)},
                   {"apa", ms(s.apa)},
                   {"lack_of_data", s.lack_of_data},
                   {"breakpoint", s.breakpoint},
                   {"all_learned", s.all_learned},
                   {"probes", s.probes},
                   {"probe_unknown_rate", s.probe_unknown_rate},
                   {"protocol_seconds", c.protocol_seconds}});
  }
  return out.dump(2) + "\n";
}

std::string AccuracyPlotSvg(const ExperimentResult& run,
                            const std::string& title, double threshold) {
  Frame f;
  f.top = 92;
  f.height = 380;
  f.x_max = std::max(1, run.qci);
  f.y_max = 1.0;
  std::ostringstream svg;
  svg << Header(f);
  Axes(svg, f, title, "question / correction iterations", "protocol accuracy",
       0.2, 1);
  for (const auto& intro : run.introductions) {
    if (intro.known_categories < 2) continue;
    const double x = f.X(intro.after_asks);
    svg << "<line x1=\"" << Fixed(x, 1) << "\" y1=\"" << f.top << "\" x2=\""
        << Fixed(x, 1) << "\" y2=\"" << Fixed(f.Y(0), 1)
        << "\" stroke=\"#9ecae1\" stroke-width=\"0.8\"/>\n"
        << "<text transform=\"translate(" << Fixed(x + 3, 1) << "," << f.top - 4
        << ") rotate(-60)\" font-size=\"8\" fill=\"#3182bd\">"
        << Escape(intro.category) << "</text>\n";
  }
  svg << "<line x1=\"" << f.left << "\" y1=\"" << Fixed(f.Y(threshold), 1)
      << "\" x2=\"" << f.width - f.right << "\" y2=\""
      << Fixed(f.Y(threshold), 1)
      << "\" stroke=\"#d62728\" stroke-dasharray=\"5,4\"/>\n"
      << "<text x=\"" << f.width - f.right - 4 << "\" y=\""
      << Fixed(f.Y(threshold) + 14, 1)
      << "\" text-anchor=\"end\" fill=\"#d62728\">tau = " << Fixed(threshold, 2)
      << "</text>\n";
  svg << "<polyline fill=\"none\" stroke=\"#1f77b4\" stroke-width=\"1.2\" "
         "points=\"";
  const size_t stride = Stride(run.iterations.size());
  for (size_t i = 0; i < run.iterations.size(); ++i) {
    if (i % stride != 0 && i + 1 != run.iterations.size()) continue;
    const auto& it = run.iterations[i];
    svg << Fixed(f.X(it.ask), 1) << "," << Fixed(f.Y(it.protocol_accuracy), 1)
        << " ";
  }
  svg << "\"/>\n</svg>\n";
  return svg.str();
}

std::string LearnedCategoriesPlotSvg(const std::vector<ExperimentResult>& runs,
                                     const std::string& title) {
  Frame f;
  int max_qci = 1, max_tlc = 1;
  for (const auto& r : runs) {
    max_qci = std::max(max_qci, r.qci);
    max_tlc = std::max(max_tlc, r.tlc);
  }
  f.x_max = max_qci;
  const double y_step = NiceStep(max_tlc, 6);
  f.y_max = std::ceil(max_tlc / y_step) * y_step;
  f.right = 140;
  std::ostringstream svg;
  svg << Header(f);
  Axes(svg, f, title, "question / correction iterations", "categories learned",
       y_step, 0);
  for (size_t r = 0; r < runs.size(); ++r) {
    const char* color = kPalette[r % 10];
    svg << "<polyline fill=\"none\" stroke=\"" << color
        << "\" stroke-width=\"1.2\" points=\"";
    int known = runs[r].introductions.size() > 1 ? 2 : 1;
    svg << Fixed(f.X(0), 1) << "," << Fixed(f.Y(known), 1) << " ";
    for (const auto& intro : runs[r].introductions) {
      if (intro.known_categories <= known) continue;
      svg << Fixed(f.X(intro.after_asks), 1) << "," << Fixed(f.Y(known), 1)
          << " " << Fixed(f.X(intro.after_asks), 1) << ","
          << Fixed(f.Y(intro.known_categories), 1) << " ";
      known = intro.known_categories;
    }
    svg << Fixed(f.X(runs[r].qci), 1) << "," << Fixed(f.Y(known), 1)
        << "\"/>\n";
    svg << "<text x=\"" << f.width - f.right + 8 << "\" y=\""
        << f.top + 12 + 14 * static_cast<double>(r) << "\" fill=\"" << color
        << "\">seed " << runs[r].seed << ": " << StopReasonName(runs[r].stop)
        << "</text>\n";
  }
  svg << "</svg>\n";
  return svg.str();
}

std::string XyPlotSvg(const std::vector<PlotSeries>& series,
                      const std::string& title, const std::string& x_label,
                      const std::string& y_label, bool diagonal) {
  Frame f;
  f.width = 560;
  f.height = 420;
  f.right = 200;
  std::ostringstream svg;
  svg << Header(f);
  Axes(svg, f, title, x_label, y_label, 0.2, 1, 1);
  if (diagonal) {
    svg << "<line x1=\"" << Fixed(f.X(0), 1) << "\" y1=\"" << Fixed(f.Y(0), 1)
        << "\" x2=\"" << Fixed(f.X(1), 1) << "\" y2=\"" << Fixed(f.Y(1), 1)
        << "\" stroke=\"#999\" stroke-dasharray=\"4,3\"/>\n";
  }
  for (size_t s = 0; s < series.size(); ++s) {
    const char* color = kPalette[s % 10];
    const auto& pts = series[s].points;
    if (series[s].markers) {
      for (const auto& [x, y] : pts) {
        svg << "<circle cx=\"" << Fixed(f.X(x), 1) << "\" cy=\""
            << Fixed(f.Y(y), 1) << "\" r=\"3.5\" fill=\"" << color << "\"/>\n";
      }
      svg << "<polyline fill=\"none\" stroke=\"" << color
          << "\" stroke-width=\"0.8\" points=\"";
    } else {
      svg << "<polyline fill=\"none\" stroke=\"" << color
          << "\" stroke-width=\"1.5\" points=\"";
    }
    const size_t stride = Stride(pts.size());
    for (size_t i = 0; i < pts.size(); i += stride) {
      svg << Fixed(f.X(pts[i].first), 1) << "," << Fixed(f.Y(pts[i].second), 1)
          << " ";
    }
    if (!pts.empty()) {
      svg << Fixed(f.X(pts.back().first), 1) << ","
          << Fixed(f.Y(pts.back().second), 1);
    }
    svg << "\"/>\n";
    svg << "<text x=\"" << f.width - f.right + 8 << "\" y=\""
        << f.top + 12 + 14 * static_cast<double>(s) << "\" fill=\"" << color
        << "\">" << Escape(series[s].name) << "</text>\n";
  }
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace engram::eval
