"""What a user runs around the engine: the command line, compare, plot, regress, translate."""
