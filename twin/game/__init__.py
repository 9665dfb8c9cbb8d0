"""The game: the robot's whole loop closed, from seeing the board to explaining its move.

Pure modules (the engine over UCI, the gesture rule, explanations) stand beside the loop that
joins perception, engine and motion; see docs/game.md.
"""
