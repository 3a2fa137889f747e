// Reports of the simulated-teacher evaluation: per-run JSON, the summary
// table in the paper's columns (Markdown), and SVG plots of protocol
// accuracy and of learned categories against iterations.
//
// Pure functions from results to text; the caller writes the files.
// Thread-safe.
#ifndef ENGRAM_TOOLS_EVAL_REPORT_H_
#define ENGRAM_TOOLS_EVAL_REPORT_H_

#include <string>
#include <utility>
#include <vector>

#include "tools/eval/simulated_teacher.h"

namespace engram::eval {

/// One evaluated configuration (descriptor + learner) over several runs.
struct ConfigResult {
  std::string descriptor;
  std::string learner;
  std::vector<ExperimentResult> runs;
  /// Wall time of the protocol runs (descriptors excluded), seconds.
  double protocol_seconds = 0;
};

/// Every iteration of one run as JSON (`view_paths` maps view ids to the
/// file names written beside them; may be empty).
std::string ExperimentJson(const ExperimentResult& run,
                           const ConfigResult& config,
                           const std::vector<std::string>& view_paths);

/// The paper's columns (QCI, ALC, AIC, GCA, APA, stop reason), mean ± sample
/// standard deviation over the runs, one row per configuration.
std::string SummaryMarkdown(const std::vector<ConfigResult>& configs);

/// Machine-readable form of the same summary.
std::string SummaryJson(const std::vector<ConfigResult>& configs);

/// Protocol accuracy against iterations for one run, the threshold dashed,
/// each category introduction a vertical line labelled with its name.
std::string AccuracyPlotSvg(const ExperimentResult& run,
                            const std::string& title, double threshold);

/// Categories learned against iterations, one line per run.
std::string LearnedCategoriesPlotSvg(const std::vector<ExperimentResult>& runs,
                                     const std::string& title);

/// `v` with `digits` decimals ("%.*f").
std::string FormatFixed(double v, int digits);

/// One line of XyPlotSvg.
struct PlotSeries {
  std::string name;
  std::vector<std::pair<double, double>> points;
  /// Marks instead of a line.
  bool markers = false;
};

/// Lines on the unit square [0, 1] x [0, 1] (ROC curves, reliability
/// diagrams), the diagonal dashed when `diagonal`, with a legend.
std::string XyPlotSvg(const std::vector<PlotSeries>& series,
                      const std::string& title, const std::string& x_label,
                      const std::string& y_label, bool diagonal);

}  // namespace engram::eval

#endif  // ENGRAM_TOOLS_EVAL_REPORT_H_
