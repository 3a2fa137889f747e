-- The hashes of secrets that were deleted or replaced: a revoked secret is
-- never stored as a token again, whoever offers it (the tokens file read at
-- every start, an import, an admin), so a revocation survives restarts.
CREATE TABLE revoked_tokens (
  token_sha256 TEXT PRIMARY KEY,
  name         TEXT NOT NULL,
  revoked_at   TEXT NOT NULL,
  revoked_by   TEXT NOT NULL
) STRICT;
