"""Planning in the plane: configuration graph, path states and regions, the wrench,
the report and its figures.
"""
