// engram::client::Client: the C++ client of engramd's HTTP/JSON API.
//
// One method per operation of docs/api.md, taking and returning the wire
// types of api/messages.h. Errors come back as the Status the server sent
// (its JSON error body decoded: same code, same message), or Unavailable
// when the server cannot be reached. Clouds are sent in the encoding of
// ClientOptions (xyz32 by default: compact and exact for float32 sensors).
// last_exchange() keeps the last request and its answer as they went, for
// callers that print the server's JSON verbatim or tell an error the server
// sent from no answer at all.
//
// Links only engram_api and cpp-httplib. A Client keeps one keep-alive
// connection and is not thread-safe: use one per thread (they are cheap).
#ifndef ENGRAM_CLIENTS_CPP_ENGRAM_CLIENT_H_
#define ENGRAM_CLIENTS_CPP_ENGRAM_CLIENT_H_

#include <map>
#include <memory>
#include <optional>
#include <string>

#include "api/cloud.h"
#include "api/json_fields.h"
#include "api/messages.h"
#include "api/routes.h"
#include "api/scene_messages.h"
#include "common/status.h"

namespace engram::client {

struct ClientOptions {
  std::string host = "127.0.0.1";
  int port = 8080;
  /// The bearer token; empty sends no Authorization header.
  std::string token;
  int timeout_ms = 30000;
  api::CloudEncoding encoding = api::CloudEncoding::kXyz32;
  /// When true, a cloud with colours goes as xyzrgb32 where `encoding` is
  /// xyz32 (colours kept, coordinates still exact float32); a cloud without
  /// colours goes as `encoding`.
  bool send_colors = false;
  /// When true, every request carries X-Engram-After-Change with the
  /// newest change this client's own writes made (last_change()), so that
  /// whichever replica answers has applied them: read-your-writes across
  /// replicas of one database (docs/fleet.md).
  bool read_your_writes = false;
};

/// An HTTP answer as it came, for callers (and tests) that need the status
/// line and body themselves.
struct RawResponse {
  int status = 0;
  std::string body;
  std::string content_type;
};

/// The last request a Client sent and what came back.
struct Exchange {
  std::string method;
  /// The path with its query.
  std::string path;
  /// The answer as it came; `response.status` is 0 when none came (cannot
  /// connect, connection lost, timeout) or the client refused the request
  /// before sending it (an argument it rejects, such as a negative TrackID).
  RawResponse response;
};

class Client {
 public:
  explicit Client(ClientOptions options);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  StatusOr<api::Json> Health();
  StatusOr<api::Json> Info();
  /// The Prometheus text of /metrics.
  StatusOr<std::string> Metrics();

  /// ask-category.
  StatusOr<api::RecognizeResponse> Recognize(const api::RecognizeRequest& r);
  /// teach-category; correct-category when r.correction.
  StatusOr<api::TeachViewResponse> TeachView(const std::string& category,
                                             const api::TeachViewRequest& r);
  StatusOr<api::CategoryList> ListCategories();
  StatusOr<api::Json> GetCategory(const std::string& name);
  StatusOr<api::Json> DeleteCategory(const std::string& name);

  /// teach-affordance.
  StatusOr<api::TeachAffordanceResponse> TeachAffordance(
      const std::string& affordance, const api::TeachAffordanceRequest& r);
  StatusOr<api::Json> ListAffordances();

  /// teach-grasp.
  StatusOr<api::TeachGraspResponse> TeachGrasp(const api::TeachGraspRequest& r);
  StatusOr<api::Json> ListGrasps();
  /// grasp.
  StatusOr<api::PlanGraspResponse> PlanGrasp(const api::PlanGraspRequest& r);

  StatusOr<api::Json> Export();
  StatusOr<api::Json> Import(const api::Json& bundle);

  // ---- scenes and tracked objects (a robot's working memory) ----

  /// POST /v1/robots/{robot}/scenes: detects, tracks and recognises the
  /// objects on the table. The cloud goes in its own encoding when that is
  /// kPcd (the file's bytes, with its own layout), else in the client's;
  /// an organized cloud (height > 1, NaN points kept) always goes as xyz32.
  /// A scene without a table answers `table` absent and no objects;
  /// InvalidArgument naming the field for a bad robot name or body.
  StatusOr<api::SceneResponse> PostScene(const std::string& robot,
                                         const api::SceneRequest& r);
  /// GET /v1/robots: {"robots": [{"robot", "frames", "objects",
  /// "updated"}]}.
  StatusOr<api::Json> ListRobots();
  /// GET /v1/robots/{robot}: one robot's summary. NotFound naming a robot
  /// that has sent no scene.
  StatusOr<api::RobotSummaryWire> GetRobot(const std::string& robot);
  /// GET /v1/robots/{robot}/objects: the world model. NotFound naming a
  /// robot that has sent no scene.
  StatusOr<api::ObjectListResponse> ListObjects(const std::string& robot);
  /// GET /v1/robots/{robot}/objects/{track_id}[?epoch=E]. NotFound naming
  /// the track.
  StatusOr<api::SceneObjectWire> GetObject(
      const std::string& robot, int64_t track_id,
      const std::optional<std::string>& epoch = std::nullopt);
  /// GET /v1/robots/{robot}/scene[?after=N]: {"frame", "encoding", "count",
  /// "data"} for display, or nullopt when `after` is the latest frame (the
  /// server's 204).
  StatusOr<std::optional<api::Json>> LatestScene(
      const std::string& robot, std::optional<int64_t> after = std::nullopt);
  /// By TrackID, each with the track's latest view; answers as the
  /// cloud-carrying endpoints. `epoch`, when given, is the epoch of the
  /// scene answer the TrackID came from (api::SceneResponse::epoch): the
  /// server refuses the request with Aborted (409, "stale epoch: ...") when
  /// the robot's working memory is no longer that one (docs/fleet.md).
  /// teach-category (correct-category when `correction`).
  StatusOr<api::TeachViewResponse> TeachTrack(
      const std::string& robot, int64_t track_id, const std::string& category,
      bool correction = false,
      const std::optional<std::string>& epoch = std::nullopt);
  /// ask-category.
  StatusOr<api::RecognizeResponse> RecognizeTrack(
      const std::string& robot, int64_t track_id,
      const std::optional<std::string>& epoch = std::nullopt);
  /// teach-affordance.
  StatusOr<api::TeachAffordanceResponse> TeachTrackAffordance(
      const std::string& robot, int64_t track_id, const std::string& affordance,
      const std::optional<std::string>& epoch = std::nullopt);
  /// teach-grasp: X_WG in the frame of the robot's scene cloud (kinesthetic
  /// teaching), approaching along its +z.
  StatusOr<api::TeachGraspResponse> TeachTrackGrasp(
      const std::string& robot, int64_t track_id, const api::WirePose& X_WG,
      const std::string& affordance,
      const std::optional<std::string>& epoch = std::nullopt);
  /// grasp: plans for the track's latest view (templates of `affordance`
  /// when given, else of the recognised one), within `workspace`.
  StatusOr<api::PlanGraspResponse> PlanTrackGrasp(
      const std::string& robot, int64_t track_id,
      const std::optional<std::string>& affordance = std::nullopt,
      const std::optional<api::WireWorkspace>& workspace = std::nullopt,
      const std::optional<std::string>& epoch = std::nullopt);

  /// Admin: creates a token and returns {"name", "role", "token"}.
  StatusOr<api::Json> CreateToken(const std::string& name,
                                  const std::string& role);

  /// Sends any request as is. `token` overrides the client's (an empty
  /// string sends none). Unavailable when there is no answer at all.
  StatusOr<RawResponse> Send(
      const std::string& method, const std::string& path,
      const std::string& body = "",
      const std::string& content_type = "application/json",
      const std::optional<std::string>& token = std::nullopt);

  /// The request the last method call sent (Send included) and its answer:
  /// with a typed method, the JSON the typed answer was parsed from, byte
  /// for byte; after a failed call, whether the server answered (and with
  /// which HTTP status) or not. Valid until the next call.
  const Exchange& last_exchange() const { return last_; }

  /// The newest change id a write answer of this client carried
  /// (X-Engram-Change; 0 before the first).
  int64_t last_change() const { return last_change_; }
  /// From now on every request carries X-Engram-After-Change: `change`
  /// (or last_change() when newer, with read_your_writes): the replica
  /// answers once it has applied that change, or 503 with Retry-After
  /// after its bound (GET /readyz says how far it is). 0 sends none.
  void ReadAfter(int64_t change) { read_after_ = change; }

 private:
  // Sends the request and records it and its answer in last_; Unavailable
  // when no answer came, OK otherwise (whatever the HTTP status).
  Status Issue(const std::string& method, const std::string& path,
               const std::string& body, const std::string& content_type,
               const std::optional<std::string>& token);
  // 2xx: the parsed JSON body; otherwise the server's error as a Status.
  StatusOr<api::Json> Call(const std::string& method, const std::string& path,
                           const api::Json* body);
  // Call on a row of the route table: its method, its path with `params`.
  StatusOr<api::Json> Route(api::RouteId id,
                            const std::map<std::string, std::string>& params,
                            const api::Json* body);
  // The encoding `cloud` goes in (ClientOptions::encoding, send_colors).
  api::CloudEncoding EncodingFor(const api::WireCloud& cloud) const;

  class Impl;
  ClientOptions options_;
  std::unique_ptr<Impl> impl_;
  Exchange last_;
  int64_t last_change_ = 0;
  int64_t read_after_ = 0;
};

/// Percent-encodes a path segment (RFC 3986 unreserved characters stay).
std::string EncodePathSegment(const std::string& segment);

}  // namespace engram::client

#endif  // ENGRAM_CLIENTS_CPP_ENGRAM_CLIENT_H_
