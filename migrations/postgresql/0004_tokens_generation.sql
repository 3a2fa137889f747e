-- A counter of changes to the tokens, bumped by a trigger in the transaction
-- of every insert, update and delete: each engramd serving this database
-- (replicas on one database) reads this one row to learn that another has
-- created, replaced or revoked a token, and only then reloads the tokens.
CREATE TABLE tokens_generation (
  id         integer PRIMARY KEY CHECK (id = 1),
  generation bigint NOT NULL
);
INSERT INTO tokens_generation (id, generation) VALUES (1, 0);
CREATE FUNCTION tokens_generation_bump() RETURNS trigger
LANGUAGE plpgsql AS $$
BEGIN
  UPDATE tokens_generation SET generation = generation + 1 WHERE id = 1;
  RETURN NULL;
END;
$$;
CREATE TRIGGER tokens_generation_after_insert AFTER INSERT ON tokens
  FOR EACH ROW EXECUTE FUNCTION tokens_generation_bump();
CREATE TRIGGER tokens_generation_after_update AFTER UPDATE ON tokens
  FOR EACH ROW EXECUTE FUNCTION tokens_generation_bump();
CREATE TRIGGER tokens_generation_after_delete AFTER DELETE ON tokens
  FOR EACH ROW EXECUTE FUNCTION tokens_generation_bump();
