# The paper's two mazes x four of its primitive sets x {rrt, sst, lattice} x 5 seeds: 120 runs.
#   mprrt bench examples/bench_paper.yaml --out results/bench_paper
# Kill it (Ctrl-C) and run it again: only the runs missing from runs.jsonl are run.
name: paper-mazes
seeds: 5
robot: {radius: 0.5}
goal_tolerance: 0.5
budget: {time_limit: 2.0}
report:
  times: [0.05, 0.25, 1.0, 2.0]
maps:
  - maze_small
  - maze_large
primitives: [CAR1, CAR2, TURTLE1, TURTLE2]
planners:
  - rrt                          # stops at its first path
  - sst                          # anytime: keeps improving for its whole budget
  - lattice                      # Hybrid A*: the cheapest path at its resolution (seed-independent)
