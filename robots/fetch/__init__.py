"""The fetch robot: a Fetch-like gripper over a table, its tasks and its oracle teacher."""
