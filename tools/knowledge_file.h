// The local knowledge file of `engram teach`, `ask`, `grasp` and the other
// commands on files (tools/knowledge_command.cc): everything the three
// learners know, with the descriptor settings it was learned with, as one
// JSON document replaced atomically on every change. The descriptors and
// templates are stored, so a file is read back without recomputing them;
// the server's export bundle (server/knowledge_bundle.h) carries raw clouds
// instead. Not thread-safe: one command owns the file while it runs.
#ifndef ENGRAM_TOOLS_KNOWLEDGE_FILE_H_
#define ENGRAM_TOOLS_KNOWLEDGE_FILE_H_

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "common/flags.h"
#include "common/status.h"
#include "models/affordance_memory.h"
#include "models/category_model.h"
#include "models/grasp_memory.h"
#include "perception/good.h"
#include "perception/pose.h"

namespace engram::tools {

/// Everything the three learners know, plus the descriptor settings it was
/// learned with.
struct Knowledge {
  perception::GoodParams good;
  models::CategoryModel categories;
  models::AffordanceMemory affordances;
  models::GraspMemory grasps;
  int64_t next_instance = 1;
  int64_t next_template = 1;
};

/// A file's knowledge, and the affordance descriptors stored next to the
/// memory (loading replays them in id order).
struct LoadedFile {
  Knowledge knowledge;
  nlohmann::json affordance_instances = nlohmann::json::array();
};

/// The knowledge file at `path`. A file that does not exist is NotFound
/// when `must_exist`, else empty knowledge with the settings of `flags`
/// (--count-mode, --scaled-mass, --unknown-threshold, --bins; InvalidArgument
/// for bad ones). DataLoss for a file that is not an engram knowledge file
/// or is damaged.
StatusOr<LoadedFile> LoadKnowledge(const std::string& path, bool must_exist,
                                   const Flags& flags);

/// Writes to a temporary file, syncs it and renames it over `path`, so a
/// crash leaves either the old or the new knowledge, never half of one.
/// Unavailable when the file cannot be written.
Status SaveKnowledge(const std::string& path, const LoadedFile& file);

/// [x, y, z].
nlohmann::json VectorJson(const Eigen::Vector3d& v);
/// {"position": [x, y, z], "orientation_xyzw": [x, y, z, w]}.
nlohmann::json PoseJson(const perception::Pose& pose);

}  // namespace engram::tools

#endif  // ENGRAM_TOOLS_KNOWLEDGE_FILE_H_
