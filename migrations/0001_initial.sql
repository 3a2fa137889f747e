-- engram's knowledge base, version 1.
-- Every change is one transaction that also writes its audit_log row.
-- Times are ISO 8601 UTC strings; clouds are storage/cloud_blob.h blobs
-- (zlib-compressed float32 points, optional colours); descriptors are
-- float32 little-endian arrays.

CREATE TABLE settings (
  key   TEXT PRIMARY KEY,
  value TEXT NOT NULL
) STRICT;

CREATE TABLE categories (
  id         INTEGER PRIMARY KEY,
  name       TEXT NOT NULL UNIQUE,
  created_at TEXT NOT NULL,
  created_by TEXT NOT NULL
) STRICT;

CREATE TABLE views (
  id          INTEGER PRIMARY KEY,
  category_id INTEGER NOT NULL REFERENCES categories(id) ON DELETE CASCADE,
  cloud       BLOB NOT NULL,
  point_count INTEGER NOT NULL,
  descriptor  BLOB NOT NULL,
  points_used INTEGER NOT NULL,
  frame       TEXT NOT NULL,
  correction  INTEGER NOT NULL CHECK (correction IN (0, 1)),
  taught_by   TEXT NOT NULL,
  taught_at   TEXT NOT NULL
) STRICT;
CREATE INDEX views_by_category ON views(category_id, id);

CREATE TABLE affordance_instances (
  id             INTEGER PRIMARY KEY,
  affordance     TEXT NOT NULL,
  cloud          BLOB NOT NULL,
  point_count    INTEGER NOT NULL,
  table_normal_x REAL NOT NULL,
  table_normal_y REAL NOT NULL,
  table_normal_z REAL NOT NULL,
  descriptor     BLOB NOT NULL,
  frame          TEXT NOT NULL,
  taught_by      TEXT NOT NULL,
  taught_at      TEXT NOT NULL
) STRICT;
CREATE INDEX affordance_instances_by_name ON affordance_instances(affordance);

-- A grasp template keeps what the teacher showed (the object's cloud, the
-- table normal and the end-effector pose X_WG in the cloud's frame W); the
-- template features are recomputed from them at start, so they follow any
-- change of grasp parameters.
CREATE TABLE grasp_templates (
  id             INTEGER PRIMARY KEY,
  affordance     TEXT NOT NULL,
  cloud          BLOB NOT NULL,
  point_count    INTEGER NOT NULL,
  table_normal_x REAL NOT NULL,
  table_normal_y REAL NOT NULL,
  table_normal_z REAL NOT NULL,
  x REAL NOT NULL, y REAL NOT NULL, z REAL NOT NULL,
  qx REAL NOT NULL, qy REAL NOT NULL, qz REAL NOT NULL, qw REAL NOT NULL,
  frame          TEXT NOT NULL,
  taught_by      TEXT NOT NULL,
  taught_at      TEXT NOT NULL
) STRICT;

-- Bearer tokens, stored as the hex SHA-256 of the secret: a stolen database
-- file does not give access to the server.
CREATE TABLE tokens (
  id           INTEGER PRIMARY KEY,
  name         TEXT NOT NULL UNIQUE,
  role         TEXT NOT NULL
               CHECK (role IN ('admin', 'teacher', 'robot', 'reader')),
  token_sha256 TEXT NOT NULL UNIQUE,
  created_at   TEXT NOT NULL,
  created_by   TEXT NOT NULL
) STRICT;

CREATE TABLE audit_log (
  id      INTEGER PRIMARY KEY,
  at      TEXT NOT NULL,
  actor   TEXT NOT NULL,
  action  TEXT NOT NULL,
  subject TEXT NOT NULL,
  detail  TEXT NOT NULL
) STRICT;
