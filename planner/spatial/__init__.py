"""Planning in 3-D: the lazy configuration graph, heuristics, search, states and
error cones, regions and strategies, sensitivity, the report and its figures.
"""
