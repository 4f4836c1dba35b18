"""Baselines to run side by side with mprrt.

- :func:`naive.naive_rrt`: the same Algorithm 1 in naive pure Python with per-call shapely
  collision checks, like the paper's public code.
- :func:`ompl_rrt.ompl_control_rrt` and :func:`ompl_rrt.ompl_geometric_dubins`: OMPL's
  ``oc.RRT`` over the same primitives and ``og.RRT`` in a Dubins space (needs ``pip install
  'mprrt[ompl]'``; importable without it).

``python -m benchmarks.baselines`` prints a small timing table.
"""
