"""Floor 3: the table scene, its rendering and the capture model (docs/architecture.md)."""
