#include "storage/postgres_connection.h"

#include <libpq-fe.h>
#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <type_traits>
#include <utility>

#include "common/check.h"

namespace engram::storage::internal {
namespace {

static_assert(std::is_same_v<Oid, unsigned>, "libpq's Oid is unsigned int");

// The types of pg_type that the store sends and reads.
constexpr Oid kBoolOid = 16;
constexpr Oid kByteaOid = 17;
constexpr Oid kInt8Oid = 20;
constexpr Oid kInt2Oid = 21;
constexpr Oid kInt4Oid = 23;
constexpr Oid kTextOid = 25;
constexpr Oid kFloat8Oid = 701;

// Binary format is big-endian.
uint64_t ReadBigEndian(const char* p, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | static_cast<unsigned char>(p[i]);
  return v;
}

std::string BigEndian(uint64_t v, int n) {
  std::string out(static_cast<size_t>(n), '\0');
  for (int i = n - 1; i >= 0; --i) {
    out[static_cast<size_t>(i)] = static_cast<char>(v & 0xff);
    v >>= 8;
  }
  return out;
}

bool StartsWith(const std::string& s, const char* prefix) {
  return s.compare(0, std::strlen(prefix), prefix) == 0;
}

// libpq's message on one line, without its trailing newline, and with every
// secret (the password) replaced.
std::string Clean(std::string message,
                  const std::vector<std::string>& secrets) {
  for (const std::string& secret : secrets) {
    if (secret.empty()) continue;
    for (size_t at = message.find(secret); at != std::string::npos;
         at = message.find(secret, at + 3)) {
      message.replace(at, secret.size(), "***");
    }
  }
  std::string out;
  for (char c : message) {
    if (c == '\n' || c == '\t' || c == '\r') {
      if (!out.empty() && out.back() != ' ') out += ' ';
    } else {
      out += c;
    }
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

// PostgreSQL's SQLSTATE as a Status code: the machine's condition (the
// server unreachable, shutting down, out of resources, a lock or
// serialization conflict, no permission, read-only) is Unavailable, as for
// SQLite; a constraint AlreadyExists; corruption DataLoss; a value the
// database refuses InvalidArgument; anything else Internal.
StatusCode CodeOf(const std::string& sqlstate) {
  const std::string cls = sqlstate.substr(0, 2);
  if (cls == "08" || cls == "53" || cls == "57" || cls == "58" || cls == "40" ||
      sqlstate == "55P03" || sqlstate == "55006" || sqlstate == "25006" ||
      sqlstate == "42501") {
    return StatusCode::kUnavailable;
  }
  if (cls == "23") return StatusCode::kAlreadyExists;
  if (sqlstate == "XX001" || sqlstate == "XX002") return StatusCode::kDataLoss;
  if (cls == "22") return StatusCode::kInvalidArgument;
  return StatusCode::kInternal;
}

// Where the passwords of `uri` are, as written (percent-encoded or not):
// (begin, length) of the user part's and of each password= parameter's.
std::vector<std::pair<size_t, size_t>> PasswordSpans(const std::string& uri) {
  std::vector<std::pair<size_t, size_t>> spans;
  const size_t scheme = uri.find("://");
  if (scheme == std::string::npos) return spans;
  const size_t start = scheme + 3;
  const size_t end = std::min(uri.find_first_of("/?", start), uri.size());
  const size_t at = uri.rfind('@', end);
  if (at != std::string::npos && at >= start && at < end) {
    const size_t colon = uri.find(':', start);
    if (colon < at) spans.push_back({colon + 1, at - colon - 1});
  }
  const size_t query = uri.find('?', end);
  if (query == std::string::npos) return spans;
  for (size_t p = query + 1; p < uri.size();) {
    const size_t amp = std::min(uri.find('&', p), uri.size());
    const size_t key = std::strlen("password=");
    if (uri.compare(p, key, "password=") == 0 && amp >= p + key) {
      spans.push_back({p + key, amp - p - key});
    }
    p = amp + 1;
  }
  return spans;
}

// A port list ("5432" or "5432,5433"): numbers in 1..65535.
bool ValidPorts(const std::string& ports) {
  size_t start = 0;
  while (start <= ports.size()) {
    const size_t comma = std::min(ports.find(',', start), ports.size());
    const std::string one = ports.substr(start, comma - start);
    if (!one.empty()) {
      if (one.size() > 5 ||
          one.find_first_not_of("0123456789") != std::string::npos) {
        return false;
      }
      const int port = std::stoi(one);
      if (port < 1 || port > 65535) return false;
    }
    start = comma + 1;
  }
  return true;
}

}  // namespace

std::string RedactPostgresUri(const std::string& uri) {
  std::string out = uri;
  const std::vector<std::pair<size_t, size_t>> spans = PasswordSpans(uri);
  // From the last, so that the earlier spans stay where they are.
  for (auto it = spans.rbegin(); it != spans.rend(); ++it) {
    out.replace(it->first, it->second, "***");
  }
  return out;
}

StatusOr<PgConnectInfo> ParsePostgresUri(const std::string& uri,
                                         int connect_timeout_s,
                                         int lock_timeout_ms) {
  PgConnectInfo info;
  info.lock_timeout_ms = lock_timeout_ms;
  for (const auto& [begin, length] : PasswordSpans(uri)) {
    info.secrets.push_back(uri.substr(begin, length));
  }
  if (!StartsWith(uri, "postgresql://") && !StartsWith(uri, "postgres://")) {
    return InvalidArgumentError(
        "not a PostgreSQL connection URI (postgresql://[user@]host[:port]/"
        "database)");
  }
  info.redacted = RedactPostgresUri(uri);
  char* error = nullptr;
  PQconninfoOption* options = PQconninfoParse(uri.c_str(), &error);
  if (options == nullptr) {
    std::string message =
        error != nullptr ? Clean(error, info.secrets) : "out of memory";
    PQfreemem(error);
    return InvalidArgumentError("malformed PostgreSQL URI " + info.redacted +
                                ": " + message);
  }
  std::string ports;
  for (const PQconninfoOption* o = options; o->keyword != nullptr; ++o) {
    if (o->val == nullptr) continue;
    const std::string keyword = o->keyword;
    if (keyword == "client_encoding") continue;
    if (keyword == "password") info.secrets.push_back(o->val);
    if (keyword == "port") ports = o->val;
    info.keywords.push_back(keyword);
    info.values.push_back(o->val);
  }
  PQconninfoFree(options);
  if (!ValidPorts(ports)) {
    return InvalidArgumentError("malformed PostgreSQL URI " + info.redacted +
                                ": port '" + ports +
                                "' is not a number in 1..65535");
  }
  const auto set_default = [&info](const char* keyword, std::string value) {
    if (std::find(info.keywords.begin(), info.keywords.end(), keyword) ==
        info.keywords.end()) {
      info.keywords.push_back(keyword);
      info.values.push_back(std::move(value));
    }
  };
  set_default("connect_timeout", std::to_string(connect_timeout_s));
  set_default("keepalives", "1");
  set_default("keepalives_idle", "10");
  set_default("keepalives_interval", "5");
  set_default("keepalives_count", "3");
  set_default("fallback_application_name", "engram");
  info.keywords.push_back("client_encoding");
  info.values.push_back("UTF8");
  return info;
}

PgParams& PgParams::Add(unsigned type, std::string bytes) {
  types_.push_back(type);
  values_.push_back(std::move(bytes));
  nulls_.push_back(false);
  return *this;
}

PgParams& PgParams::Int(int64_t v) {
  return Add(kInt8Oid, BigEndian(static_cast<uint64_t>(v), 8));
}

PgParams& PgParams::Double(double v) {
  uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  return Add(kFloat8Oid, BigEndian(bits, 8));
}

PgParams& PgParams::Bool(bool v) {
  return Add(kBoolOid, std::string(1, v ? '\1' : '\0'));
}

PgParams& PgParams::Text(std::string v) { return Add(kTextOid, std::move(v)); }

PgParams& PgParams::Bytes(std::string v) {
  return Add(kByteaOid, std::move(v));
}

PgParams& PgParams::NullText() {
  Add(kTextOid, "");
  nulls_.back() = true;
  return *this;
}

int64_t PgRow::Int(int col) const {
  if (PQgetisnull(result_, row_, col)) return 0;
  const char* p = PQgetvalue(result_, row_, col);
  const int n = PQgetlength(result_, row_, col);
  const Oid type = PQftype(result_, col);
  if (type == kInt8Oid && n == 8) {
    return static_cast<int64_t>(ReadBigEndian(p, 8));
  }
  if (type == kInt4Oid && n == 4) {
    return static_cast<int32_t>(static_cast<uint32_t>(ReadBigEndian(p, 4)));
  }
  if (type == kInt2Oid && n == 2) {
    return static_cast<int16_t>(static_cast<uint16_t>(ReadBigEndian(p, 2)));
  }
  if (type == kBoolOid && n == 1) return p[0] != 0 ? 1 : 0;
  KS_CHECK(false) << "postgresql: column " << col << " of type " << type
                  << " read as an integer";
  return 0;
}

double PgRow::Double(int col) const {
  if (PQgetisnull(result_, row_, col)) return 0;
  KS_CHECK(PQftype(result_, col) == kFloat8Oid &&
           PQgetlength(result_, row_, col) == 8)
      << "postgresql: column " << col << " read as a double";
  const uint64_t bits = ReadBigEndian(PQgetvalue(result_, row_, col), 8);
  double v = 0;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

std::string PgRow::Text(int col) const {
  if (PQgetisnull(result_, row_, col)) return std::string();
  return std::string(PQgetvalue(result_, row_, col),
                     static_cast<size_t>(PQgetlength(result_, row_, col)));
}

PgResult::PgResult(pg_result* result) : result_(result, PQclear) {}

int PgResult::rows() const { return PQntuples(result_.get()); }

int64_t PgResult::affected() const {
  const char* n = PQcmdTuples(result_.get());
  return n == nullptr || *n == '\0' ? 0 : std::stoll(n);
}

StatusOr<std::unique_ptr<PgConnection>> PgConnection::Connect(
    const PgConnectInfo& info) {
  std::vector<const char*> keywords, values;
  for (size_t i = 0; i < info.keywords.size(); ++i) {
    keywords.push_back(info.keywords[i].c_str());
    values.push_back(info.values[i].c_str());
  }
  keywords.push_back(nullptr);
  values.push_back(nullptr);
  pg_conn* conn = PQconnectdbParams(keywords.data(), values.data(), 0);
  if (conn == nullptr) {
    return UnavailableError("postgresql: cannot connect to " + info.redacted +
                            ": out of memory");
  }
  if (PQstatus(conn) != CONNECTION_OK) {
    const std::string message = Clean(PQerrorMessage(conn), info.secrets);
    PQfinish(conn);
    return UnavailableError("postgresql: cannot connect to " + info.redacted +
                            ": " + message);
  }
  // Notices (NOTICE, WARNING) would go to stderr, outside engramd's log.
  PQsetNoticeProcessor(
      conn, [](void*, const char*) {}, nullptr);
  std::unique_ptr<PgConnection> out(new PgConnection(conn, info));
  RETURN_IF_ERROR(out->SetUpSession());
  return out;
}

PgConnection::~PgConnection() { PQfinish(conn_); }

Status PgConnection::SetUpSession() {
  // Explicit, whatever the server's or the database's default: a commit
  // returns only once its WAL is flushed to disk.
  return Exec(
             "SELECT set_config('synchronous_commit', 'on', false), "
             "set_config('lock_timeout', $1, false)",
             PgParams().Text(std::to_string(info_.lock_timeout_ms)),
             "set up the session")
      .status();
}

StatusOr<bool> PgConnection::WaitForNotification(int timeout_ms) {
  const auto drain = [this] {
    bool any = false;
    while (PGnotify* n = PQnotifies(conn_)) {
      any = true;
      PQfreemem(n);
    }
    return any;
  };
  const auto gone = [this]() -> Status {
    broken_ = true;
    return UnavailableError(
        "postgresql: the connection to " + info_.redacted +
        " was lost: " + Clean(PQerrorMessage(conn_), info_.secrets));
  };
  if (lost()) return gone();
  if (drain()) return true;
  pollfd fd{PQsocket(conn_), POLLIN, 0};
  if (fd.fd < 0) return gone();
  const int ready = poll(&fd, 1, std::max(0, timeout_ms));
  if (ready < 0 && errno != EINTR) return gone();
  if (ready <= 0) return false;
  if (PQconsumeInput(conn_) == 0) return gone();
  return drain();
}

bool PgConnection::lost() const {
  return broken_ || PQstatus(conn_) == CONNECTION_BAD;
}

Status PgConnection::Reconnect() {
  PQreset(conn_);
  broken_ = false;
  if (PQstatus(conn_) != CONNECTION_OK) {
    return UnavailableError(
        "postgresql: the connection to the server was lost and reconnecting "
        "to " +
        info_.redacted +
        " failed: " + Clean(PQerrorMessage(conn_), info_.secrets));
  }
  return SetUpSession();
}

Status PgConnection::Error(const pg_result* result, const std::string& what) {
  const std::string prefix = "postgresql: " + what + ": ";
  const char* state = result != nullptr
                          ? PQresultErrorField(result, PG_DIAG_SQLSTATE)
                          : nullptr;
  // An error without a SQLSTATE is libpq's own: the server went away (the
  // connection's status may turn bad only at the next call).
  if (state == nullptr || lost()) {
    broken_ = true;
    return UnavailableError(prefix + "the connection to the server was lost: " +
                            Clean(PQerrorMessage(conn_), info_.secrets));
  }
  const char* primary = PQresultErrorField(result, PG_DIAG_MESSAGE_PRIMARY);
  const std::string sqlstate = state;
  // A connection exception, or the server shutting down or crashing: the
  // server closes this connection.
  if (sqlstate.compare(0, 2, "08") == 0 || sqlstate.compare(0, 3, "57P") == 0) {
    broken_ = true;
  }
  // The primary message only: the detail may quote stored values (a
  // token's hash).
  std::string message =
      primary != nullptr ? Clean(primary, info_.secrets)
                         : Clean(PQresultErrorMessage(result), info_.secrets);
  if (!sqlstate.empty()) message += " (SQLSTATE " + sqlstate + ")";
  return Status(CodeOf(sqlstate), prefix + message);
}

StatusOr<PgResult> PgConnection::Exec(const std::string& sql,
                                      const PgParams& params,
                                      const std::string& what) {
  const size_t n = params.size();
  std::vector<const char*> values(n);
  std::vector<int> lengths(n), formats(n, 1);
  for (size_t i = 0; i < n; ++i) {
    values[i] = params.nulls()[i] ? nullptr : params.values()[i].data();
    lengths[i] = static_cast<int>(params.values()[i].size());
  }
  pg_result* r = PQexecParams(conn_, sql.c_str(), static_cast<int>(n),
                              params.types().data(), values.data(),
                              lengths.data(), formats.data(),
                              /*resultFormat=*/1);
  PgResult result(r);
  const ExecStatusType status =
      r == nullptr ? PGRES_FATAL_ERROR : PQresultStatus(r);
  if (status != PGRES_TUPLES_OK && status != PGRES_COMMAND_OK) {
    return Error(r, what);
  }
  return result;
}

Status PgConnection::ExecScript(const std::string& sql,
                                const std::string& what) {
  pg_result* r = PQexec(conn_, sql.c_str());
  const PgResult result(r);
  const ExecStatusType status =
      r == nullptr ? PGRES_FATAL_ERROR : PQresultStatus(r);
  if (status != PGRES_TUPLES_OK && status != PGRES_COMMAND_OK) {
    return Error(r, what);
  }
  return OkStatus();
}

PgTransaction::~PgTransaction() {
  if (open_ && !conn_->lost()) {
    (void)conn_->ExecScript("ROLLBACK", "roll back");
  }
}

Status PgTransaction::Begin(Kind kind) {
  kind_ = kind;
  RETURN_IF_ERROR(conn_->ExecScript(
      kind == Kind::kWrite ? "BEGIN ISOLATION LEVEL READ COMMITTED"
                           : "BEGIN ISOLATION LEVEL REPEATABLE READ READ ONLY",
      "begin"));
  open_ = true;
  return OkStatus();
}

Status PgTransaction::Commit() {
  Status s = conn_->ExecScript("COMMIT", "commit");
  open_ = false;
  if (!s.ok() && kind_ == Kind::kWrite && conn_->lost()) {
    conn_->MarkCommitInDoubt();
    return UnavailableError(s.message() +
                            " (the change may or may not be stored)");
  }
  return s;
}

}  // namespace engram::storage::internal
