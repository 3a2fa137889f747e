// engram: the command-line program. `engram help` lists the subcommands.
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "tools/commands.h"

namespace engram::tools {

const std::vector<Command>& AllCommands() {
  static const std::vector<Command> commands = {
      {"describe", "print GOOD (or table-frame GOOD) of a point cloud as JSON",
       &RunDescribe},
      {"synth", "write a seeded synthetic object view as PCD", &RunSynth},
      {"teach", "teach views of a category (local knowledge base)", &RunTeach},
      {"correct", "correct a category answer: add the views to it",
       &RunCorrect},
      {"ask", "category (posterior) and affordance of views", &RunAsk},
      {"forget", "forget a category and its views", &RunForget},
      {"teach-affordance", "teach the grasp affordance of views",
       &RunTeachAffordance},
      {"teach-grasp", "teach a grasp: end-effector pose on an object",
       &RunTeachGrasp},
      {"grasp", "plan a grasp on an object from the taught templates",
       &RunGrasp},
      {"knowledge",
       "list a local knowledge base; export or import engramd's bundle",
       &RunKnowledge},
      {"grasp-bench",
       "the 40-object grasp benchmark in MuJoCo (three methods, two rounds)",
       &RunGraspBench},
      {"datagen", "generate a seeded synthetic dataset (views or scenes)",
       &RunDatagen},
      {"eval", "run the simulated-teacher evaluation on a dataset", &RunEval},
      {"segment-eval",
       "score scene segmentation on the mOSD scenes (engram, PCL baselines)",
       &RunSegmentEval},
      {"demo-teach",
       "demonstration: prior knowledge, then scenes taught online by TrackID",
       &RunDemoTeach},
  };
  return commands;
}

namespace {

void PrintUsage(FILE* out) {
  std::fprintf(out, "usage: engram COMMAND [ARGS]\n\ncommands:\n");
  for (const Command& c : AllCommands()) {
    std::fprintf(out, "  %-12s %s\n", c.name, c.summary);
  }
  std::fprintf(out, "\n`engram COMMAND --help` describes one command.\n");
  std::fprintf(out,
               "`engram --server URL [--token T] [--json] COMMAND ...` runs "
               "ask, teach,\ncorrect, teach-affordance, teach-grasp, grasp, "
               "categories, export, import,\neval and more against a live "
               "engramd (`engram --server URL help`).\n");
}

}  // namespace
}  // namespace engram::tools

int main(int argc, char** argv) {
  using namespace engram::tools;
  if (argc < 2) {
    PrintUsage(stderr);
    return kExitUsage;
  }
  const std::string name = argv[1];
  if (IsGlobalRemoteFlag(name)) {
    return RunRemoteMode(std::vector<std::string>(argv + 1, argv + argc));
  }
  if (name == "help" || name == "--help" || name == "-h") {
    PrintUsage(stdout);
    return kExitOk;
  }
  for (const Command& c : AllCommands()) {
    if (name == c.name) {
      return c.run(std::vector<std::string>(argv + 2, argv + argc));
    }
  }
  std::fprintf(stderr, "engram: unknown command '%s'\n\n", name.c_str());
  PrintUsage(stderr);
  return kExitUsage;
}
