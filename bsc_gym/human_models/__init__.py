"""Synthetic human operators (DESIGN.md: planner + motor filters). Not yet implemented."""
