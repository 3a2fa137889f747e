-- A counter of changes to the tokens, bumped by triggers in the transaction
-- of every insert, update and delete: each engramd serving this database
-- (replicas on one file) reads this one row to learn that another has
-- created, replaced or revoked a token, and only then reloads the tokens.
CREATE TABLE tokens_generation (
  id         INTEGER PRIMARY KEY CHECK (id = 1),
  generation INTEGER NOT NULL
) STRICT;
INSERT INTO tokens_generation (id, generation) VALUES (1, 0);
CREATE TRIGGER tokens_generation_after_insert AFTER INSERT ON tokens
BEGIN
  UPDATE tokens_generation SET generation = generation + 1 WHERE id = 1;
END;
CREATE TRIGGER tokens_generation_after_update AFTER UPDATE ON tokens
BEGIN
  UPDATE tokens_generation SET generation = generation + 1 WHERE id = 1;
END;
CREATE TRIGGER tokens_generation_after_delete AFTER DELETE ON tokens
BEGIN
  UPDATE tokens_generation SET generation = generation + 1 WHERE id = 1;
END;
