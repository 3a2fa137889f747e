// libFuzzer target: the body of POST /v1/import, a knowledge bundle, decoded
// as the server decodes it (server::wire::BundleBody, JSON within its value
// budget, then server::wire::DecodeBundle, which has the knowledge service
// compute each entry's descriptor or grasp template), against an empty
// knowledge base in memory with the server's default options. Nothing is
// committed.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string_view>

#include "server/http_request.h"
#include "server/knowledge_bundle.h"
#include "server/knowledge_service.h"
#include "server/wire.h"
#include "storage/sqlite_store.h"

namespace {

struct Knowledge {
  std::unique_ptr<engram::storage::KnowledgeStore> store;
  std::unique_ptr<engram::server::KnowledgeService> service;
};

const Knowledge& EmptyKnowledge() {
  static const Knowledge* knowledge = [] {
    auto* k = new Knowledge;
    auto store = engram::storage::OpenSqliteStore(":memory:");
    if (!store.ok()) std::abort();
    k->store = std::move(*store);
    auto service = engram::server::KnowledgeService::Open(
        k->store.get(), engram::server::ServiceOptions{});
    if (!service.ok()) std::abort();
    k->service = std::move(*service);
    return k;
  }();
  return *knowledge;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const engram::server::KnowledgeService& service = *EmptyKnowledge().service;
  engram::server::HttpRequest request;
  request.method = "POST";
  request.content_type = engram::server::kJsonContentType;
  request.body = std::string_view(reinterpret_cast<const char*>(data), size);
  auto json = engram::server::wire::BundleBody(request, service.limits());
  if (!json.ok()) return 0;
  (void)engram::server::wire::DecodeBundle(*json, service.limits(), service);
  return 0;
}
