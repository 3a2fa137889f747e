// HttpLearner: the simulated teacher's agent is a live engramd, driven
// through the C++ client: teach and correct are teach-category
// (Client::TeachView), ask is ask-category (Client::Recognize).
//
// Each view is read from its file when the teacher names it and sent as
// little-endian float32 (xyz32, the client's default encoding), so the
// server computes GOOD on exactly the coordinates the in-process learner
// sees (both drop non-finite points, both keep file order): for the same
// seed the two give the same answers, iteration by iteration. That holds
// only if the server's GOOD parameters and naive Bayes count mode are the
// ones the in-process side uses, and if its knowledge base starts empty
// (every category it holds takes part in recognition and in the priors):
// CheckServerForEvaluation verifies both and says which in-process
// configuration matches.
//
// Reset() deletes every category the learner taught (an admin token is
// needed), so that the next experiment starts from an empty server again.
// Not thread-safe: one experiment drives one learner.
#ifndef ENGRAM_TOOLS_EVAL_HTTP_LEARNER_H_
#define ENGRAM_TOOLS_EVAL_HTTP_LEARNER_H_

#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "api/cloud.h"
#include "api/json_fields.h"
#include "clients/cpp/engram_client.h"
#include "common/status.h"
#include "tools/eval/features.h"
#include "tools/eval/learners.h"
#include "tools/eval/simulated_teacher.h"

namespace engram::eval {

/// What the server will compute, as the in-process specs that match it.
struct ServerConfiguration {
  DescriptorSpec descriptor;
  LearnerSpec learner;
  /// The server's GET /v1/info answer.
  api::Json info;
};

/// Reads GET /v1/info. Unavailable when there is no answer; the server's
/// own error otherwise (Unauthenticated for a bad token, ...);
/// FailedPrecondition when the knowledge base is not empty (the message
/// says how many categories and views it holds) or when its parameters are
/// ones the in-process learners cannot reproduce.
StatusOr<ServerConfiguration> CheckServerForEvaluation(client::Client& client);

/// OK when `descriptor` and `learner` compute what the server computes;
/// FailedPrecondition naming the differing parameter otherwise.
Status MatchServer(const ServerConfiguration& server,
                   const DescriptorSpec& descriptor,
                   const LearnerSpec& learner);

class HttpLearner : public Learner {
 public:
  /// `paths[v]` is the file of view v. @pre client and paths outlive the
  /// learner; the client sends clouds as xyz32 (ClientOptions' default).
  HttpLearner(client::Client* client, const std::vector<std::string>& paths);

  Status Teach(ViewId view, const std::string& category) override;
  Status Correct(ViewId view, const std::string& category) override;
  StatusOr<std::string> Ask(ViewId view) override;

  /// Deletes every category taught through this learner (Client::
  /// DeleteCategory; admin), then checks that the server holds no view.
  Status Reset();

  /// True when the last failure was no answer at all (cannot connect,
  /// connection lost, timeout) rather than an error the server sent.
  bool last_failure_unreachable() const { return last_failure_unreachable_; }
  /// Requests sent so far.
  size_t requests() const { return requests_; }

 private:
  StatusOr<const api::WireCloud*> Load(ViewId view);
  Status TeachView(ViewId view, const std::string& category, bool correction);
  // Counts the request `result` answers (the client's last) and notes
  // whether it failed for want of an answer; an error the server sent is
  // prefixed with the request and its HTTP status ("DELETE ... answered
  // 403").
  template <typename T>
  StatusOr<T> Checked(StatusOr<T> result);

  client::Client* client_;
  const std::vector<std::string>& paths_;
  std::optional<ViewId> loaded_view_;
  api::WireCloud loaded_;
  std::set<std::string> taught_;
  bool last_failure_unreachable_ = false;
  size_t requests_ = 0;
};

/// The first difference between two experiments' results (iterations,
/// introductions, metrics, stop reason), or nullopt when they are
/// identical. Floating-point fields must be equal bit for bit.
std::optional<std::string> FirstDifference(const ExperimentResult& a,
                                           const ExperimentResult& b);

}  // namespace engram::eval

#endif  // ENGRAM_TOOLS_EVAL_HTTP_LEARNER_H_
