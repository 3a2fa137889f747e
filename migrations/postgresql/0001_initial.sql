-- engram's knowledge base in PostgreSQL, version 1: the tables of
-- migrations/0001_initial.sql in PostgreSQL's types, plus the schema version
-- (SQLite keeps it in PRAGMA user_version). Every change is one transaction
-- that also writes its audit_log row. Times are ISO 8601 UTC strings; clouds
-- are storage/cloud_blob.h blobs (zlib-compressed float32 points, optional
-- colours); descriptors are float32 little-endian arrays: the same bytes as
-- in SQLite, as bytea.

-- The number of the last migration applied, updated in the transaction that
-- applies the migrations.
CREATE TABLE schema_version (
  id      integer PRIMARY KEY CHECK (id = 1),
  version integer NOT NULL
);
INSERT INTO schema_version (id, version) VALUES (1, 1);

CREATE TABLE settings (
  key   text PRIMARY KEY,
  value text NOT NULL
);

CREATE TABLE categories (
  id         bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  name       text NOT NULL UNIQUE,
  created_at text NOT NULL,
  created_by text NOT NULL
);

CREATE TABLE views (
  id          bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  category_id bigint NOT NULL REFERENCES categories(id) ON DELETE CASCADE,
  cloud       bytea NOT NULL,
  point_count bigint NOT NULL,
  descriptor  bytea NOT NULL,
  points_used bigint NOT NULL,
  frame       text NOT NULL,
  correction  boolean NOT NULL,
  taught_by   text NOT NULL,
  taught_at   text NOT NULL
);
CREATE INDEX views_by_category ON views(category_id, id);

CREATE TABLE affordance_instances (
  id             bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  affordance     text NOT NULL,
  cloud          bytea NOT NULL,
  point_count    bigint NOT NULL,
  table_normal_x double precision NOT NULL,
  table_normal_y double precision NOT NULL,
  table_normal_z double precision NOT NULL,
  descriptor     bytea NOT NULL,
  frame          text NOT NULL,
  taught_by      text NOT NULL,
  taught_at      text NOT NULL
);
CREATE INDEX affordance_instances_by_name ON affordance_instances(affordance);

-- A grasp template keeps what the teacher showed (the object's cloud, the
-- table normal and the end-effector pose X_WG in the cloud's frame W); the
-- template features are recomputed from them at start, so they follow any
-- change of grasp parameters.
CREATE TABLE grasp_templates (
  id             bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  affordance     text NOT NULL,
  cloud          bytea NOT NULL,
  point_count    bigint NOT NULL,
  table_normal_x double precision NOT NULL,
  table_normal_y double precision NOT NULL,
  table_normal_z double precision NOT NULL,
  x double precision NOT NULL,
  y double precision NOT NULL,
  z double precision NOT NULL,
  qx double precision NOT NULL,
  qy double precision NOT NULL,
  qz double precision NOT NULL,
  qw double precision NOT NULL,
  frame          text NOT NULL,
  taught_by      text NOT NULL,
  taught_at      text NOT NULL
);

-- Bearer tokens, stored as the hex SHA-256 of the secret: a stolen copy of
-- the database does not give access to the server.
CREATE TABLE tokens (
  id           bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  name         text NOT NULL UNIQUE,
  role         text NOT NULL
               CHECK (role IN ('admin', 'teacher', 'robot', 'reader')),
  token_sha256 text NOT NULL UNIQUE,
  created_at   text NOT NULL,
  created_by   text NOT NULL
);

CREATE TABLE audit_log (
  id      bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  at      text NOT NULL,
  actor   text NOT NULL,
  action  text NOT NULL,
  subject text NOT NULL,
  detail  text NOT NULL
);
