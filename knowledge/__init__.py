"""The domain model: parts, compounds, agents, capabilities, affordances, the action hierarchy,
process states, the proposal engine, policies and learning from demonstrations.

This package knows nothing of py_trees or pybullet.
"""
