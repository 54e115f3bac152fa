"""``chamferless check``: dense certification of a strategy along its path, planar and spatial."""
