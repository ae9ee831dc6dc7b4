"""aeset.app: the viser explorer (depends on the engine, never the reverse)."""
