// The commands of `engram --server URL COMMAND`, by family; each takes the
// arguments after its name and returns the exit code (remote_common.h).
// tools/remote_command.cc lists them and dispatches.
#ifndef ENGRAM_TOOLS_REMOTE_REMOTE_COMMANDS_H_
#define ENGRAM_TOOLS_REMOTE_REMOTE_COMMANDS_H_

#include <string>
#include <vector>

#include "tools/remote/remote_common.h"

namespace engram::tools::remote {

using Args = std::vector<std::string>;

// categories_commands.cc: ask-category, teach-category, correct-category,
// the categories and their views, forgetting one.
int Ask(Context& ctx, const Args& args);
int Teach(Context& ctx, const Args& args);
int Correct(Context& ctx, const Args& args);
int Categories(Context& ctx, const Args& args);
int Forget(Context& ctx, const Args& args);

// affordance_commands.cc: teach-affordance, teach-grasp, grasp planning and
// the affordance and grasp-template lists.
int TeachAffordance(Context& ctx, const Args& args);
int TeachGrasp(Context& ctx, const Args& args);
int Grasp(Context& ctx, const Args& args);
int Affordances(Context& ctx, const Args& args);
int Grasps(Context& ctx, const Args& args);

// scene_commands.cc: a robot's scenes and its world model.
int Scene(Context& ctx, const Args& args);
int Objects(Context& ctx, const Args& args);

// admin_commands.cc: the server's info, export and import of the whole
// knowledge base.
int Info(Context& ctx, const Args& args);
int Export(Context& ctx, const Args& args);
int Import(Context& ctx, const Args& args);

}  // namespace engram::tools::remote

#endif  // ENGRAM_TOOLS_REMOTE_REMOTE_COMMANDS_H_
