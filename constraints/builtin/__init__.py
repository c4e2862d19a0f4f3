"""The built-in constraints, one per file; each module registers one name."""
