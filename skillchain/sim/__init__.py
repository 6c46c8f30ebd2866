"""The robosuite side: scene building, the WorldState view, snapshots, the gymnasium adapter."""
