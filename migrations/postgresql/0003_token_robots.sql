-- The robots a token may act as (post scenes, act on tracked objects by
-- TrackID): robot names separated by commas; empty for any robot.
ALTER TABLE tokens ADD COLUMN robots text NOT NULL DEFAULT '';
