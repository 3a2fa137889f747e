-- The change log: one row for every change that alters what the learners
-- answer or who may ask (a view taught, a category deleted, an affordance
-- instance, a grasp template, a token, a setting), written in the
-- transaction of the change, with an id that grows in commit order. A
-- process serving this database applies the rows in id order to its
-- learners; SQLite's file has one such process (its lock), PostgreSQL's
-- database any number (docs/fleet.md "Replication").
CREATE TABLE change_log (
  id     INTEGER PRIMARY KEY AUTOINCREMENT,
  kind   TEXT NOT NULL CHECK (kind IN ('view', 'delete_category',
                                       'affordance_instance',
                                       'grasp_template', 'token', 'setting')),
  -- The row the change added (views, affordance_instances,
  -- grasp_templates), otherwise 0.
  ref_id INTEGER NOT NULL,
  -- The category, affordance, token name or setting key.
  name   TEXT NOT NULL
) STRICT;
