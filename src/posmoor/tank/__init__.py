"""Model tests: import tank records, plan Froude-scaled tests, compare simulation and tank."""
