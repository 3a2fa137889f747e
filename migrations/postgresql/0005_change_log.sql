-- The change log: one row for every change that alters what the learners
-- answer or who may ask (a view taught, a category deleted, an affordance
-- instance, a grasp template, a token, a setting), written in the
-- transaction of the change. Every write transaction begins by locking
-- this table (EXCLUSIVE: reads go on), so that writes are serialised and
-- the ids of this table and of the rows they add grow in commit order; a
-- replica that has applied the changes up to id N has seen every change
-- committed before N. Each transaction sends NOTIFY engram_changes at
-- commit, which wakes the replicas (docs/fleet.md "Replication").
CREATE TABLE change_log (
  id     bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  kind   text NOT NULL CHECK (kind IN ('view', 'delete_category',
                                       'affordance_instance',
                                       'grasp_template', 'token', 'setting')),
  -- The row the change added (views, affordance_instances,
  -- grasp_templates), otherwise 0.
  ref_id bigint NOT NULL,
  -- The category, affordance, token name or setting key.
  name   text NOT NULL
);
