"""Pure cores: chess logic and geometry that import neither MuJoCo, trimesh, torch nor OpenCV.

Floor 1 of the package (docs/architecture.md), beside ``twin.config``, ``twin.board_geometry``,
``twin.errors``, ``twin.files``, ``twin.images``, ``twin.arguments`` and ``twin.machine``:
everything above may import it, it imports nothing above.
"""
