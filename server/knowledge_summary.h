// KnowledgeSummary: how much the knowledge base holds, by kind. A plain
// value, read by /v1/info, /metrics and the console; its own header so that
// what reports the counts needs nothing of the service that keeps them.
#ifndef ENGRAM_SERVER_KNOWLEDGE_SUMMARY_H_
#define ENGRAM_SERVER_KNOWLEDGE_SUMMARY_H_

#include <cstddef>

namespace engram::server {

struct KnowledgeSummary {
  size_t categories = 0;
  size_t views = 0;
  size_t corrections = 0;
  size_t affordance_instances = 0;
  size_t grasp_templates = 0;
};

}  // namespace engram::server

#endif  // ENGRAM_SERVER_KNOWLEDGE_SUMMARY_H_
