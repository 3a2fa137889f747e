// engramd: the knowledge server. `engramd --help` lists the flags;
// server/config.h documents them and docs/api.md the API.
//
// Start: open (and migrate) the database (a SQLite file or a PostgreSQL
// URI, storage/open_store.h), rebuild the learners from it,
// load the tokens file, bind, write the port file, serve. SIGTERM or SIGINT:
// stop accepting, finish in-flight requests, close the database, exit 0.
#include <malloc.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "server/auth.h"
#include "server/config.h"
#include "server/http_server.h"
#include "server/knowledge_service.h"
#include "server/log.h"
#include "server/replication.h"
#include "storage/open_store.h"

namespace engram::server {
namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

Status WritePortFile(const std::string& path, int port) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << port << "\n";
    if (!out) return InternalError("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    return InternalError("cannot rename " + tmp + " to " + path);
  }
  return OkStatus();
}

StatusOr<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("cannot read " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int Run(const std::vector<std::string>& args) {
  for (const std::string& a : args) {
    if (a == "--help" || a == "-h") {
      std::fputs(ServerUsage().c_str(), stdout);
      return kExitOk;
    }
  }
  Logger log;
  StatusOr<ServerConfig> config = ParseServerFlags(args);
  if (!config.ok()) {
    std::fprintf(stderr, "engramd: %s\n\n%s", config.status().message().c_str(),
                 ServerUsage().c_str());
    return kExitUsage;
  }
  auto fail = [&log](const char* what, const Status& s) {
    log.Error(what, {{"status", s.ToString()}});
    return kExitFailure;
  };

  // Block the stop signals in every thread; one thread waits for them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  storage::StoreOptions store_options;
  store_options.sqlite.synchronous = config->synchronous;
  StatusOr<std::unique_ptr<storage::KnowledgeStore>> store =
      storage::OpenStore(config->db_path, store_options);
  if (!store.ok()) return fail("open_database", store.status());
  StatusOr<std::unique_ptr<KnowledgeService>> service =
      KnowledgeService::Open(store->get(), config->service);
  if (!service.ok()) return fail("rebuild", service.status());
  StatusOr<std::unique_ptr<TokenRegistry>> tokens =
      TokenRegistry::Load(store->get());
  if (!tokens.ok()) return fail("load_tokens", tokens.status());
  if (!config->tokens_file.empty()) {
    StatusOr<std::string> text = ReadFile(config->tokens_file);
    if (!text.ok()) return fail("tokens_file", text.status());
    StatusOr<std::vector<TokenFileEntry>> entries = ParseTokensFile(*text);
    if (!entries.ok()) return fail("tokens_file", entries.status());
    StatusOr<TokenRegistry::FileResult> applied =
        (*tokens)->AddFromFile(*entries, "tokens-file");
    if (!applied.ok()) return fail("tokens_file", applied.status());
    log.Info("tokens_file",
             {{"added", applied->added}, {"kept_as_stored", applied->kept}});
    if (!applied->revoked.empty()) {
      log.Log("warn", "tokens_file_revoked",
              {{"names", applied->revoked},
               {"message",
                "these tokens of the tokens file were revoked through the "
                "API and are not added again; remove them from the file"}});
    }
  }
  if (!config->no_auth && (*tokens)->size() == 0) {
    log.Log("warn", "no_tokens",
            {{"message",
              "no token is configured: every request will get 401; pass "
              "--tokens FILE (or --no-auth on loopback)"}});
  }

  HttpOptions http;
  http.host = config->host;
  http.port = config->port;
  http.threads = config->threads;
  http.max_body_bytes = config->max_body_bytes;
  http.keep_alive_max = config->keep_alive_max;
  http.connections = config->connections;
  http.no_auth = config->no_auth;
  http.robots_may_teach = config->robots_may_teach;
  http.access_log = config->access_log;
  // Shown by GET /v1/info and the log: a URI without its password.
  http.db_path = storage::DisplayedDb(config->db_path);
  http.web_root = config->web_root;
  http.after_change_timeout = config->after_change_timeout;
  // Keeps the learners up with changes other replicas of the database
  // commit, and says when this one is ready (GET /readyz).
  Replicator replicator(service->get(), store->get(), &log);
  replicator.Start();
  http.replicator = &replicator;
  SceneService scenes(service->get(), config->scenes);
  HttpServer server(service->get(), &scenes, tokens->get(), &log, http);
  StatusOr<int> port = server.Bind();
  if (!port.ok()) return fail("listen", port.status());
  if (!config->port_file.empty()) {
    Status s = WritePortFile(config->port_file, *port);
    if (!s.ok()) return fail("port_file", s);
  }
  const KnowledgeSummary k = (*service)->Summary();
  log.Info("listening",
           {{"url", "http://" + config->host + ":" + std::to_string(*port)},
            {"database", http.db_path},
            {"auth", config->no_auth ? "none" : "bearer"},
            {"threads", config->threads},
            {"categories", k.categories},
            {"views", k.views},
            {"affordance_instances", k.affordance_instances},
            {"grasp_templates", k.grasp_templates}});

  std::thread waiter([&] {
    int sig = 0;
    sigwait(&stop_signals, &sig);
    log.Info("stopping", {{"signal", sig == SIGTERM ? "SIGTERM" : "SIGINT"}});
    server.Stop();
  });
  Status served = server.Serve();
  if (!served.ok()) {
    // Wake the waiter so that it can be joined.
    pthread_kill(waiter.native_handle(), SIGTERM);
  }
  waiter.join();
  if (!served.ok()) return fail("serve", served);
  log.Info("stopped");
  return kExitOk;
}

}  // namespace
}  // namespace engram::server

int main(int argc, char** argv) {
  // A scene request allocates several 4-7 MB buffers. By default glibc maps
  // each afresh and unmaps it on free, so every first touch of a page is a
  // page fault (a sixth of a 640x480 scene's CPU on this kind of virtual
  // machine, docs/performance.md "Scenes"). Keeping buffers up to 64 MB in
  // the heap, and trimming it only above 256 MB free, reuses those pages.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  // Each arena keeps up to that much free memory, and glibc makes up to 8
  // arenas a core for the 64 workers: an export built on one worker, the
  // next on another, each left its peak behind (docs/testing.md, "Soak
  // test"). A few arenas bound what stays; the threads' caches still serve
  // small allocations without a lock, and after a large answer the worker
  // trims the heap (server/guarded_http.cc).
  mallopt(M_ARENA_MAX, 4);
  return engram::server::Run(std::vector<std::string>(argv + 1, argv + argc));
}
