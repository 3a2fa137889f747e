-- The hashes of secrets that were deleted or replaced: a revoked secret is
-- never stored as a token again, whoever offers it (the tokens file read at
-- every start, an import, an admin), so a revocation survives restarts.
CREATE TABLE revoked_tokens (
  token_sha256 text PRIMARY KEY,
  name         text NOT NULL,
  revoked_at   text NOT NULL,
  revoked_by   text NOT NULL
);
