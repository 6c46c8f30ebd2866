"""skillchain: long-horizon robot manipulation by skill chaining."""
