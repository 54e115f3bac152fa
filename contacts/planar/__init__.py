"""The planar (tab-and-slot) peg: model and the 14 configurations, statics and
regions, the thesis closed forms, and the rule-derived enumeration (thesis
Chapter 2).
"""
