"""The thesis's planar formulation: the 14-configuration graph, its states and δ regions, one
wrench for the chosen path, the report and its figures, and the passive linkage."""
