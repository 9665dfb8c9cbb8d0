"""Floor 2: the generated meshes and textures and the Panda model (docs/architecture.md)."""
